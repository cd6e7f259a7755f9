#include "frame_pairer.hpp"

#include <cstdlib>

namespace thermomap::host {

void FramePairer::push(Image frame, bool rgb) {
  (rgb ? lastRgb_ : lastThermal_) = frame.stamp;
  noteStamp(frame.stamp);
  (rgb ? rgbQ_ : thermalQ_).push_back(std::move(frame));
}

std::optional<FramePair> FramePairer::next(bool flushing) {
  if (empty()) return std::nullopt;
  const bool rgbFirst = !rgbQ_.empty() && (thermalQ_.empty() || rgbQ_.front().stamp <= thermalQ_.front().stamp);
  std::deque<Image>& headQ = rgbFirst ? rgbQ_ : thermalQ_;
  std::deque<Image>& otherQ = rgbFirst ? thermalQ_ : rgbQ_;
  const Nanoseconds t = headQ.front().stamp;
  const bool partnerHere = !otherQ.empty() && std::llabs(otherQ.front().stamp - t) <= tolerance_;
  // The partner may still come while the other camera has sent nothing at or after this frame's
  // window and has not been silent for the timeout.
  const Nanoseconds lastOther = rgbFirst ? lastThermal_ : lastRgb_;
  const bool partnerPossible = !partnerHere && otherQ.empty() && lastOther < t + tolerance_ &&
                               latest_ - (lastOther >= 0 ? lastOther : first_) < timeout_;
  if (!flushing && partnerPossible) return std::nullopt;
  FramePair pair;
  std::optional<Image>& head = rgbFirst ? pair.rgb : pair.thermal;
  std::optional<Image>& partner = rgbFirst ? pair.thermal : pair.rgb;
  head = std::move(headQ.front());
  headQ.pop_front();
  if (partnerHere) {
    partner = std::move(otherQ.front());
    otherQ.pop_front();
  }
  return pair;
}

}  // namespace thermomap::host
