// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "stamp_order.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace fdm {
namespace ros_node {

StampOrder::Verdict StampOrder::Check(double stamp, double clock, const Limits& limits) {
  Verdict v;
  const bool have_clock = clock != 0;
  if (have_clock && stamp > clock + limits.max_ahead) {
    std::ostringstream s;
    s << "stamp " << std::fixed << stamp << " is " << stamp - clock << " s ahead of the clock ("
      << clock << ", ~max_stamp_ahead " << limits.max_ahead
      << " s); frame dropped, tf buffer cleared";
    v.kind = Verdict::kAhead;
    v.message = s.str();
    return v;
  }
  const bool clock_back = have_last_clock_ && have_clock && clock < last_clock_;
  if (have_clock) {
    last_clock_ = clock;
    have_last_clock_ = true;
  }
  const bool jump_forward = have_last_stamp_ && stamp - last_stamp_ > limits.jump_forward;
  const bool jump_back = have_last_stamp_ && last_stamp_ - stamp > limits.jump_back;
  if (!(jump_forward || jump_back)) {
    jump_agreeing_ = 0;
    if (have_last_stamp_ && stamp <= last_stamp_) {
      ++out_of_order_;
      std::ostringstream s;
      s << "stamp " << std::fixed << stamp << " not after the previous frame's " << last_stamp_
        << "; frame dropped";
      v.kind = Verdict::kOutOfOrder;
      v.message = s.str();
    }
    return v;
  }
  const bool back_in_line = jump_back && have_prev_stamp_ && stamp > prev_stamp_;
  if (!clock_back && back_in_line) {
    // The previous frame was the one out of line (stamped ahead).
    ++out_of_order_;
    char line[400];
    std::snprintf(line, sizeof(line),
                  "stamp %.6f is %.6f s before the previous frame's (%.6f) but after the one "
                  "before it (%.6f): the previous frame was stamped out of order; going on "
                  "(%lu out-of-order frames so far)",
                  stamp, last_stamp_ - stamp, last_stamp_, prev_stamp_,
                  static_cast<unsigned long>(out_of_order_));
    v.message = line;
    last_stamp_ = prev_stamp_;
    jump_agreeing_ = 0;
    return v;
  }
  if (!clock_back) {
    const bool agrees = jump_agreeing_ > 0 && stamp > jump_last_stamp_ &&
                        stamp - jump_last_stamp_ <= limits.jump_back;
    jump_agreeing_ = agrees ? jump_agreeing_ + 1 : 1;
    jump_last_stamp_ = stamp;
  }
  std::ostringstream s;
  s << "stamp " << std::fixed << stamp << " is " << std::abs(stamp - last_stamp_) << " s "
    << (jump_back ? "before" : "after") << " the previous frame's (" << last_stamp_;
  if (!clock_back && jump_agreeing_ < kJumpAgreement) {
    ++out_of_order_;
    s << ") while the clock did not jump back: frame dropped as out of order (" << out_of_order_
      << " so far; " << kJumpAgreement
      << " consecutive frames agreeing on the jump reset the map)";
    v.kind = Verdict::kOutOfOrder;
    v.message = s.str();
    return v;
  }
  s << "): time jumped " << (jump_back ? "back" : "forward")
    << (clock_back ? " (with the clock)" : " (several frames agree)")
    << ", the map is reset and the tf buffer cleared";
  v.kind = Verdict::kJump;
  v.back = jump_back;
  v.message = s.str();
  jump_agreeing_ = 0;
  return v;
}

void StampOrder::Accept(double stamp) {
  prev_stamp_ = last_stamp_;
  have_prev_stamp_ = have_last_stamp_;
  last_stamp_ = stamp;
  have_last_stamp_ = true;
}

void StampOrder::Reset() {
  have_last_stamp_ = false;
  have_prev_stamp_ = false;
  jump_agreeing_ = 0;
}

}  // namespace ros_node
}  // namespace fdm
