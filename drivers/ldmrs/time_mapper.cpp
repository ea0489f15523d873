// Scanner-to-host time mapping by a windowed minimum of the receive offset (see time_mapper.hpp).
#include "drivers/ldmrs/time_mapper.hpp"

#include <algorithm>

namespace evigrid::drivers::ldmrs {

TimeMapper::TimeMapper(std::size_t window, Micros jump_threshold, int jump_confirm)
    : ring_(std::max<std::size_t>(window, 1)), jump_threshold_(jump_threshold), jump_confirm_(std::max(jump_confirm, 1)) {}

void TimeMapper::reset() {
  head_ = 0;
  count_ = 0;
  above_ = 0;
  estimate_ = Micros{0};
}

void TimeMapper::restart(Micros raw) {
  reset();
  ring_[0] = raw;
  head_ = 1 % ring_.size();
  count_ = 1;
  estimate_ = raw;
}

Micros TimeMapper::update(Timestamp sensor_end, Timestamp host_receive) {
  const Micros raw = host_receive - sensor_end;
  if (count_ == 0) {
    restart(raw);
    return estimate_;
  }
  if (raw < estimate_ - jump_threshold_) {
    ++jumps_;
    restart(raw);
    return estimate_;
  }
  if (raw > estimate_ + jump_threshold_) {
    if (++above_ >= jump_confirm_) {
      ++jumps_;
      restart(raw);
    }
    // A single late scan stays out of the window.
    return estimate_;
  }
  above_ = 0;
  ring_[head_] = raw;
  head_ = (head_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  estimate_ = *std::min_element(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(count_));
  return estimate_;
}

}  // namespace evigrid::drivers::ldmrs
