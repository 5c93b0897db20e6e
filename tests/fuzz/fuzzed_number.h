// A double from the fuzzer's bytes, as the harnesses want them: any bit pattern (NaN, infinities,
// denormals), one of the harness's special values (limits and the values just past them), a small
// number or one within +-wide.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstring>

namespace hrisim::fuzz {

/// One of four kinds of double, chosen by the input: raw bits, `special`, [-1, 1] or [-wide, wide].
template <std::size_t N>
double FuzzedNumber(FuzzedDataProvider& in, const double (&special)[N], double wide) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: {
      const std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
      double v;
      std::memcpy(&v, &bits, sizeof v);
      return v;
    }
    case 1:
      return in.PickValueInArray(special);
    case 2:
      return in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
    default:
      return in.ConsumeFloatingPointInRange<double>(-wide, wide);
  }
}

}  // namespace hrisim::fuzz
