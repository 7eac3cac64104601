// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A g++ stand-in for Xilinx's hls::stream (used when neither __SYNTHESIS__
// nor the Xilinx header is available). Same interface for what the kernel
// uses (read/write, operator>>/<<, empty, full, size, a name), but stricter
// than Xilinx's C-simulation model. Two ways to run, chosen per update by the
// thread that runs map_update_top (no global setting):
//
//   sequential (default; C-simulation, the `dataflow` emulation mode)
//     the dataflow processes run one after the other and every FIFO is
//     unbounded, as in Xilinx's csim;
//     - a read from an empty stream aborts with the stream's name: in
//       hardware that read would block forever (a dataflow deadlock);
//     - a stream destroyed with data left in it aborts as well (the units did
//       not consume what they were sent), unless a StreamAudit is active on
//       the thread, which then records the leftover for a test to assert on.
//
//   concurrent (an hls::ConcurrentScope is alive on the calling thread; the
//   `concurrent` emulation mode)
//     every process of a DataflowRegion (dataflow_region.h) runs on its own
//     thread; every stream created while the scope is alive is bounded at its
//     declared depth (FDM_STREAM_DEPTH; Vitis' default of 2 otherwise), and
//     read() / write() block on an empty / full FIFO as the RTL handshake
//     does. A watchdog in the shared context sees the moment every live
//     process is blocked (a deadlock: nothing can make progress) and aborts
//     the region with hls::DeadlockError naming each blocked process, the FIFO
//     it waits on and the fill level of every FIFO.
//
// Every local channel of map_update_top is destroyed at the end of each
// update, so each update checks that all FIFOs drained (not after a
// deadlock, whose FIFOs hold data by definition).
//
// This file is C-simulation only (heap memory, threads), never synthesized.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <stdexcept>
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

/// Thrown by a concurrent dataflow region (and inside its processes) when
/// every live process is blocked on a FIFO. what() names them.
class DeadlockError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace csim {

class ConcurrentContext;

/// Vitis HLS' depth for a stream without a STREAM pragma.
constexpr std::size_t kDefaultStreamDepth = 2;

/// The part of a stream the concurrent context needs: name, fill level,
/// depth, the two wait queues.
class ChannelBase {
 public:
  ChannelBase(const char* name, ConcurrentContext* ctx) : name_(name), ctx_(ctx) {}
  const std::string& name() const { return name_; }
  std::size_t count() const { return count_; }
  std::size_t depth() const { return depth_; }

 protected:
  friend class ConcurrentContext;
  std::string name_;
  ConcurrentContext* ctx_;
  std::size_t depth_ = kDefaultStreamDepth;
  std::size_t count_ = 0;  // elements held (== the deque's size)
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  int readers_waiting_ = 0;
  int writers_waiting_ = 0;
};

/// One process of a concurrent region, as the watchdog sees it.
struct ProcessState {
  enum class State { kRunning, kBlockedRead, kBlockedWrite, kDone };
  std::string name;
  State state = State::kRunning;
  const ChannelBase* channel = nullptr;  // what it waits on while blocked
};

/// Shared state of one concurrent update: one mutex for every FIFO of the
/// region (each operation is short), the registered channels, the processes
/// and the deadlock watchdog.
class ConcurrentContext {
 public:
  std::mutex& mutex() { return mutex_; }
  bool aborted() const { return aborted_; }
  const std::string& report() const { return report_; }

  /// The context of the concurrent scope alive on this thread (or null).
  static ConcurrentContext*& Current() {
    // C-simulation only: set by ConcurrentScope for the duration of one call.
    thread_local ConcurrentContext* current = nullptr;
    return current;
  }
  /// The process this thread runs (null outside a concurrent region).
  static ProcessState*& CurrentProcess() {
    thread_local ProcessState* current = nullptr;
    return current;
  }

  void Register(ChannelBase* c) {
    std::lock_guard<std::mutex> lock(mutex_);
    channels_.push_back(c);
  }
  void Unregister(ChannelBase* c) {
    std::lock_guard<std::mutex> lock(mutex_);
    channels_.erase(std::remove(channels_.begin(), channels_.end(), c), channels_.end());
  }
  /// The thread setting up a region counts as one live process that never
  /// blocks until it has started every process (so the first process to
  /// block cannot look like a deadlock of one).
  void HoldForSetup() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++live_;
  }
  void ReleaseSetup() {
    std::lock_guard<std::mutex> lock(mutex_);
    --live_;
    CheckDeadlock();
  }
  void AddProcess(ProcessState* p) {
    std::lock_guard<std::mutex> lock(mutex_);
    processes_.push_back(p);
    ++live_;
  }
  /// A process returned (or threw): it no longer counts as live; the rest
  /// may now all be blocked.
  void FinishProcess(ProcessState* p) {
    std::lock_guard<std::mutex> lock(mutex_);
    p->state = ProcessState::State::kDone;
    --live_;
    CheckDeadlock();
  }
  /// Abort the region (a process failed); wakes every blocked process.
  void Abort(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    AbortLocked(why);
  }
  void ForgetProcesses() {
    std::lock_guard<std::mutex> lock(mutex_);
    processes_.clear();
    live_ = 0;
    blocked_ = 0;
  }

  /// Blocks the calling process on `c` (caller holds `lock` and has seen `c`
  /// empty for a read or full for a write). Returns when woken; the caller
  /// re-checks its condition. Throws DeadlockError once the region aborted.
  void Wait(std::unique_lock<std::mutex>& lock, ChannelBase* c, bool reading) {
    if (aborted_) throw DeadlockError(report_);
    ProcessState* me = CurrentProcess();
    if (me == nullptr) {
      throw std::logic_error("hls::stream '" + c->name_ + "': blocking " +
                             (reading ? "read from an empty" : "write to a full") +
                             " FIFO outside a dataflow process of the concurrent region");
    }
    me->state = reading ? ProcessState::State::kBlockedRead : ProcessState::State::kBlockedWrite;
    me->channel = c;
    ++blocked_;
    int& waiting = reading ? c->readers_waiting_ : c->writers_waiting_;
    ++waiting;
    CheckDeadlock();
    if (!aborted_) (reading ? c->not_empty_ : c->not_full_).wait(lock);
    --waiting;
    --blocked_;
    me->state = ProcessState::State::kRunning;
    me->channel = nullptr;
    if (aborted_) throw DeadlockError(report_);
  }
  /// After a write (reading == false) or read: wake the other side.
  static void Notify(ChannelBase* c, bool wrote) {
    if (wrote) {
      if (c->readers_waiting_ > 0) c->not_empty_.notify_one();
    } else {
      if (c->writers_waiting_ > 0) c->not_full_.notify_one();
    }
  }

 private:
  // Deadlock: every live process is blocked and each one's condition still
  // holds (a process notified but not yet scheduled has a satisfied
  // condition and will run). Exact, as every change happens under mutex_.
  void CheckDeadlock() {
    if (aborted_ || live_ == 0 || blocked_ < live_) return;
    for (const ProcessState* p : processes_) {
      if (p->state == ProcessState::State::kBlockedRead && p->channel->count_ != 0) return;
      if (p->state == ProcessState::State::kBlockedWrite && p->channel->count_ < p->channel->depth_)
        return;
    }
    std::string r = "dataflow deadlock: all " + std::to_string(live_) +
                    " live processes are blocked:";
    for (const ProcessState* p : processes_) {
      if (p->state == ProcessState::State::kBlockedRead) {
        r += " " + p->name + " reads '" + p->channel->name_ + "' (empty);";
      } else if (p->state == ProcessState::State::kBlockedWrite) {
        r += " " + p->name + " writes '" + p->channel->name_ + "' (full, " +
             std::to_string(p->channel->count_) + "/" + std::to_string(p->channel->depth_) + ");";
      }
    }
    std::string done;
    for (const ProcessState* p : processes_) {
      if (p->state == ProcessState::State::kDone) done += (done.empty() ? "" : ", ") + p->name;
    }
    if (!done.empty()) r += " finished: " + done + ";";
    r += " FIFOs (fill/depth):";
    for (const ChannelBase* c : channels_) {
      r += " " + c->name_ + " " + std::to_string(c->count_) + "/" + std::to_string(c->depth_) +
           (c->count_ == 0 ? " empty" : c->count_ >= c->depth_ ? " full" : "") + ",";
    }
    r.back() = '.';
    AbortLocked(r);
  }
  void AbortLocked(const std::string& why) {
    if (aborted_) return;
    aborted_ = true;
    report_ = why;
    for (ChannelBase* c : channels_) {
      c->not_empty_.notify_all();
      c->not_full_.notify_all();
    }
  }

  std::mutex mutex_;
  std::vector<ChannelBase*> channels_;
  std::vector<ProcessState*> processes_;
  int live_ = 0;
  int blocked_ = 0;
  bool aborted_ = false;
  std::string report_;
};

}  // namespace csim

/// While alive on a thread, map_update_top called on that thread runs its
/// dataflow region concurrently with bounded FIFOs (one context per scope,
/// so per update; nothing global).
class ConcurrentScope {
 public:
  ConcurrentScope() : previous_(csim::ConcurrentContext::Current()) {
    csim::ConcurrentContext::Current() = &context_;
  }
  ~ConcurrentScope() { csim::ConcurrentContext::Current() = previous_; }
  ConcurrentScope(const ConcurrentScope&) = delete;
  ConcurrentScope& operator=(const ConcurrentScope&) = delete;
  csim::ConcurrentContext& context() { return context_; }

 private:
  csim::ConcurrentContext* previous_;
  csim::ConcurrentContext context_;
};

template <typename T>
class stream : private csim::ChannelBase {
 public:
  stream() : stream("unnamed") {}
  explicit stream(const char* name) : ChannelBase(name, csim::ConcurrentContext::Current()) {
    if (ctx_ != nullptr) ctx_->Register(this);
  }
  stream(const stream&) = delete;
  stream& operator=(const stream&) = delete;

  ~stream() {
    if (ctx_ != nullptr) {
      ctx_->Unregister(this);
      if (ctx_->aborted()) return;  // a deadlocked region leaves data by definition
    }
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

  /// The depth of the STREAM pragma (FDM_STREAM_DEPTH); bounds the FIFO in
  /// a concurrent region, ignored (unbounded) in sequential C-simulation.
  void set_depth(std::size_t depth) {
    if (depth == 0) throw std::invalid_argument("hls::stream '" + name_ + "': depth 0");
    depth_ = depth;
  }

  void write(const T& value) {
    if (ctx_ == nullptr) {
      fifo_.push_back(value);
      count_ = fifo_.size();
      return;
    }
    std::unique_lock<std::mutex> lock(ctx_->mutex());
    while (count_ >= depth_) ctx_->Wait(lock, this, /*reading=*/false);
    fifo_.push_back(value);
    count_ = fifo_.size();
    csim::ConcurrentContext::Notify(this, /*wrote=*/true);
  }
  void operator<<(const T& value) { write(value); }

  T read() {
    if (ctx_ == nullptr) {
      if (fifo_.empty()) {
        std::fprintf(stderr,
                     "hls::stream '%s': read from an empty stream (in hardware this read would "
                     "block forever: dataflow deadlock)\n",
                     name_.c_str());
        std::abort();
      }
      T value = fifo_.front();
      fifo_.pop_front();
      count_ = fifo_.size();
      return value;
    }
    std::unique_lock<std::mutex> lock(ctx_->mutex());
    while (count_ == 0) ctx_->Wait(lock, this, /*reading=*/true);
    T value = fifo_.front();
    fifo_.pop_front();
    count_ = fifo_.size();
    csim::ConcurrentContext::Notify(this, /*wrote=*/false);
    return value;
  }
  void read(T& value) { value = read(); }
  void operator>>(T& value) { value = read(); }

  bool empty() const { return size() == 0; }
  /// Unbounded (never full) in sequential C-simulation, as in Xilinx's model.
  bool full() const { return ctx_ != nullptr && size() >= depth_; }
  std::size_t size() const {
    if (ctx_ == nullptr) return fifo_.size();
    std::lock_guard<std::mutex> lock(ctx_->mutex());
    return count_;
  }
  const std::string& name() const { return name_; }
  using ChannelBase::depth;

 private:
  std::deque<T> fifo_;
};

}  // namespace hls

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_STREAM_SHIM_H_
