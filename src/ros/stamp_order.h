// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The node's view of time: whether a frame's stamp may be mapped, given the
// stamps mapped before it and the ROS clock. A stamp far ahead of the clock
// is refused (mapped, it would make every later frame look like a jump
// back). A jump (back beyond `jump_back`, forward beyond `jump_forward`)
// resets the map when the clock itself jumped back (a looped bag: tf2's
// buffer does the same) or when kJumpAgreement consecutive frames agree on
// it (a restarted source on wall time); a single frame stamped out of line
// is dropped and counted, and a frame back in line after one stamped ahead
// goes on. Pure logic: the node acts on the verdict (clears tf, resets the
// map). One thread (the mapping thread's).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_STAMP_ORDER_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_STAMP_ORDER_H_

#include <cstdint>
#include <string>

namespace fdm {
namespace ros_node {

class StampOrder {
 public:
  static constexpr int kJumpAgreement = 3;
  struct Limits {
    double max_ahead = 10;      ///< s (~max_stamp_ahead)
    double jump_forward = 60;   ///< s (~reset_on_time_jump_forward)
    double jump_back = 1;       ///< s (~reset_on_time_jump_back)
  };
  struct Verdict {
    enum Kind {
      kMap,         ///< map the frame (message: a warning to log, or "")
      kAhead,       ///< refuse it: stamped ahead of the clock (message: why)
      kOutOfOrder,  ///< refuse it: out of order, counted (message: why)
      kJump,        ///< time jumped: reset the map, then map it (message: the warning)
    } kind = kMap;
    bool back = false;  ///< kJump: backwards
    std::string message;
  };

  /// The verdict on a frame stamped `stamp` (s) at ROS time `clock` (s, 0:
  /// no clock yet). Accept the stamp once the frame is mapped.
  Verdict Check(double stamp, double clock, const Limits& limits);
  /// The frame stamped `stamp` was mapped.
  void Accept(double stamp);
  /// The map was reset: the next stamp starts anew (the clock is kept).
  void Reset();
  /// Frames dropped or found out of order so far.
  uint64_t out_of_order() const { return out_of_order_; }

 private:
  double last_stamp_ = 0;
  bool have_last_stamp_ = false;
  double prev_stamp_ = 0;  // the accepted frame's before last_stamp_
  bool have_prev_stamp_ = false;
  double last_clock_ = 0;
  bool have_last_clock_ = false;
  int jump_agreeing_ = 0;  // frames agreeing on a jump the clock did not make
  double jump_last_stamp_ = 0;
  uint64_t out_of_order_ = 0;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_STAMP_ORDER_H_
