// Arbitrary receiver bytes interleaved with arbitrary encoder samples and time steps: the
// Localizer must neither crash nor let NaN/inf into its pose or covariance.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "executor/localization/localizer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const swath::LocalFrame frame(swath::GeoPoint{45.478, 9.234, 167.5});
  swath::loc::Localizer loc(swath::loc::LocalizerConfig{}, frame);
  double t = 0;
  std::int64_t left = 0, right = 0;
  std::size_t i = 0;
  // Each record: 1 control byte; low bit 0 = a chunk of (control >> 1) receiver bytes,
  // 1 = an encoder sample with two signed tick deltas. Every record advances time.
  while (i < size) {
    const std::uint8_t c = data[i++];
    t += 0.001 * (1 + (c % 64));
    if ((c & 1U) == 0) {
      const std::size_t n = std::min<std::size_t>(c >> 1, size - i);
      loc.on_gnss_bytes(t, {data + i, n});
      i += n;
    } else if (i + 2 <= size) {
      left += static_cast<std::int8_t>(data[i]);
      right += static_cast<std::int8_t>(data[i + 1]);
      i += 2;
      loc.on_wheel_ticks(t, left, right);
    }
  }
  loc.predict_to(t + 0.05);
  const swath::Pose2 p = loc.pose();
  const swath::loc::LocalizerHealth h = loc.health();
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad) ||
      !loc.filter().covariance().allFinite() || !(h.sigma_yaw_rad >= 0.0)) {
    std::abort();
  }
  return 0;
}
