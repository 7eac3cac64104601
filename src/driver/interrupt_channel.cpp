// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/interrupt_channel.h"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

#include "src/driver/driver_error.h"

namespace fdm {

InterruptChannel::InterruptChannel(int fd, std::string what) : fd_(fd), what_(std::move(what)) {}

void InterruptChannel::Arm() {
  const int32_t one = 1;
  ssize_t n;
  do {
    n = ::write(fd_, &one, sizeof(one));
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(sizeof(one))) {
    throw DriverError("cannot re-arm the interrupt of " + what_ +
                          " (write of 1 to the UIO file failed; does the UIO driver support "
                          "irqcontrol, i.e. is it uio_pdrv_genirq / generic-uio?)",
                      what_, n < 0 ? errno : EIO);
  }
}

InterruptEvent InterruptChannel::ReadCount() {
  InterruptEvent ev;
  uint32_t count = 0;
  ssize_t n;
  do {
    n = ::read(fd_, &count, sizeof(count));
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(sizeof(count))) {
    throw DriverError("cannot read the interrupt count of " + what_, what_, n < 0 ? errno : EIO);
  }
  ev.fired = true;
  ev.count = count;
  if (have_count_) {
    const uint32_t delta = count - last_count_;  // wraps like the kernel's counter
    ev.missed = delta > 1 ? delta - 1 : 0;
  }
  have_count_ = true;
  last_count_ = count;
  ++received_;
  missed_ += ev.missed;
  return ev;
}

InterruptEvent InterruptChannel::Wait(int timeout_ms) {
  struct pollfd p;
  p.fd = fd_;
  p.events = POLLIN;
  p.revents = 0;
  int r;
  do {
    r = ::poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms);
  } while (r < 0 && errno == EINTR);
  if (r < 0) throw DriverError("poll() on the interrupt of " + what_ + " failed", what_, errno);
  if (r == 0) return InterruptEvent{};
  if (p.revents & (POLLERR | POLLNVAL)) {
    throw DriverError("poll() on the interrupt of " + what_ + " reports an error", what_, EIO);
  }
  if (!(p.revents & POLLIN)) {
    throw DriverError("interrupt file of " + what_ + " hung up", what_, EPIPE);
  }
  return ReadCount();
}

int InterruptChannel::DrainStale() {
  int n = 0;
  while (Wait(0).fired) ++n;
  return n;
}

}  // namespace fdm
