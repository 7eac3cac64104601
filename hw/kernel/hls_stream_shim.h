// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A g++ stand-in for Xilinx's hls::stream (used when neither __SYNTHESIS__
// nor the Xilinx header is available). Same interface for what the kernel
// uses (read/write, operator>>/<<, empty, full, size, a name), but stricter
// than Xilinx's C-simulation model:
//   - a read from an empty stream aborts with the stream's name: in hardware
//     that read would block forever (a dataflow deadlock), so C-simulation must
//     not quietly return a default value;
//   - a stream destroyed with data left in it aborts as well (the units did
//     not consume what they were sent), unless a StreamAudit is active on the
//     thread, which then records the leftover for a test to assert on.
// Every local channel of map_update_top is destroyed at the end of each
// update, so each C-simulated update checks that all FIFOs drained.
//
// This file is C-simulation only (the deque is heap memory, which the
// synthesizable kernel never uses).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace hls {

/// Records, for the streams destroyed on this thread while it is alive, their
/// names and how many elements each still held. Tests use it to assert that
/// every FIFO of an update was drained (and that the check ran at all).
class StreamAudit {
 public:
  StreamAudit() : previous_(Current()) { Current() = this; }
  ~StreamAudit() { Current() = previous_; }
  StreamAudit(const StreamAudit&) = delete;
  StreamAudit& operator=(const StreamAudit&) = delete;

  /// Number of streams destroyed while this audit was active.
  std::size_t streams_checked() const { return checked_; }
  /// (name, leftover element count) of every stream destroyed non-empty.
  const std::vector<std::pair<std::string, std::size_t>>& leftovers() const { return leftovers_; }

  static StreamAudit*& Current() {
    // C-simulation instrumentation only: which audit (if any) the streams of
    // this thread report to.
    thread_local StreamAudit* current = nullptr;
    return current;
  }
  void Record(const std::string& name, std::size_t left) {
    ++checked_;
    if (left != 0) leftovers_.emplace_back(name, left);
  }

 private:
  StreamAudit* previous_;
  std::size_t checked_ = 0;
  std::vector<std::pair<std::string, std::size_t>> leftovers_;
};

template <typename T>
class stream {
 public:
  stream() : name_("unnamed") {}
  explicit stream(const char* name) : name_(name) {}
  stream(const stream&) = delete;
  stream& operator=(const stream&) = delete;

  ~stream() {
    StreamAudit* audit = StreamAudit::Current();
    if (audit != nullptr) {
      audit->Record(name_, fifo_.size());
    } else if (!fifo_.empty()) {
      std::fprintf(stderr,
                   "hls::stream '%s' destroyed with %zu unread element(s): a unit did not consume "
                   "everything it was sent (C-simulation FIFO check)\n",
                   name_.c_str(), fifo_.size());
      std::abort();
    }
  }

  void write(const T& value) { fifo_.push_back(value); }
  void operator<<(const T& value) { write(value); }

  T read() {
    if (fifo_.empty()) {
      std::fprintf(stderr,
                   "hls::stream '%s': read from an empty stream (in hardware this read would block "
                   "forever: dataflow deadlock)\n",
                   name_.c_str());
      std::abort();
    }
    T value = fifo_.front();
    fifo_.pop_front();
    return value;
  }
  void read(T& value) { value = read(); }
  void operator>>(T& value) { value = read(); }

  bool empty() const { return fifo_.empty(); }
  /// C-simulation FIFOs are unbounded (as in Xilinx's model).
  bool full() const { return false; }
  std::size_t size() const { return fifo_.size(); }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::deque<T> fifo_;
};

}  // namespace hls

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_
