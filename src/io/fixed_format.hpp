#pragma once
/// \file
/// printf's "%f" (fixed, 6 decimals, correctly rounded, ties to even) for the magnitudes a result file
/// holds, at a fraction of std::to_chars's cost; everything else goes to std::to_chars.

#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <fmt/format.h>

namespace mot3d::io::detail {

__extension__ using Uint128 = unsigned __int128;  // GCC and Clang; __extension__ keeps -Wpedantic quiet

/// "00", "01", ..., "99": two digits a lookup.
inline constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/// The most write_fixed6 writes: the longest finite double in fixed notation with 6 decimals, and a sign.
inline constexpr std::size_t kMaxFixed6 = 400;

/// Writes "[-]whole.ffffff" for n = round(|v| * 10^6) into p and returns the end.
inline char* write_scaled6(char* p, bool negative, std::uint64_t n) noexcept {
  if (negative) *p++ = '-';  // "%f" keeps the sign of -0.0 and of what rounds to it
  std::uint64_t whole = n / 1000000;
  auto frac = static_cast<std::uint32_t>(n % 1000000);
  if (whole < 100) {  // most of a result file: a digit or two
    if (whole >= 10) *p++ = kDigitPairs[2 * whole];
    *p++ = kDigitPairs[2 * whole + 1];
  } else {
    char digits[20];
    char* q = digits + sizeof digits;
    do {
      *--q = static_cast<char>('0' + whole % 10);
      whole /= 10;
    } while (whole != 0);
    for (; q != digits + sizeof digits; ++q) *p++ = *q;
  }
  *p++ = '.';
  for (int k = 4; k >= 0; k -= 2) {  // three digit pairs, last first
    const std::uint32_t pair = frac % 100;
    frac /= 100;
    p[k] = kDigitPairs[2 * pair];
    p[k + 1] = kDigitPairs[2 * pair + 1];
  }
  return p + 6;
}

/// Writes v as "%f" would into buf (at least kMaxFixed6 bytes) and returns the end.
inline char* write_fixed6(char* buf, double v) noexcept {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  const bool negative = (bits >> 63) != 0;
  // Most values in double arithmetic: p = |v| * 10^6 is the exact product rounded, off by at most half an
  // ulp, below p * 2^-52. Where p's fraction is further than that from one half, the exact product's
  // fraction is on the same side of it (and an integer part a rounding away only happens next to a whole
  // number, far from a half), so rounding p gives the exact product's rounding. Ties and near-ties (and NaN,
  // infinities, magnitudes from 2^52 / 10^6 up) take the exact path below.
  const double scaled = std::fabs(v) * 1e6;
  if (scaled < 0x1p52) {
    const auto n = static_cast<std::uint64_t>(scaled);
    const double fraction = scaled - static_cast<double>(n);  // exact below 2^52
    if (std::fabs(fraction - 0.5) > scaled * 0x1p-52) return write_scaled6(buf, negative, n + (fraction > 0.5));
  }

  const auto biased = static_cast<int>((bits >> 52) & 0x7FF);
  const std::uint64_t fraction = bits & ((std::uint64_t{1} << 52) - 1);
  // v = m * 2^e exactly.
  const std::uint64_t m = biased == 0 ? fraction : fraction | (std::uint64_t{1} << 52);
  const int e = biased == 0 ? -1074 : biased - 1075;
  // Exact and fast while |v| * 10^6 stays below 2^62 (|v| below about 4.6e12); the rest, non-finite
  // values included, is std::to_chars's.
  if (biased == 0x7FF || e > 9) {
    const auto [end, ec] = std::to_chars(buf, buf + 400, v, std::chars_format::fixed, 6);
    return ec == std::errc() ? end : fmt::format_to(buf, "{:f}", v);
  }
  // r = round-half-even(|v| * 10^6), from the exact product m * 10^6 (below 2^73).
  const Uint128 x = static_cast<Uint128>(m) * 1000000u;
  Uint128 r = 0;
  if (e >= 0) {
    r = x << e;  // e <= 9: below 2^82, and below 2^62 when it matters (checked next)
  } else if (-e < 80) {
    const int s = -e;
    const Uint128 q = x >> s;
    const Uint128 rem = x - (q << s);
    const Uint128 half = static_cast<Uint128>(1) << (s - 1);
    r = q + ((rem > half || (rem == half && (q & 1) != 0)) ? 1 : 0);
  }  // else x / 2^s < 2^73 / 2^80: rounds to 0
  if (r >= (static_cast<Uint128>(1) << 62)) {
    const auto [end, ec] = std::to_chars(buf, buf + 400, v, std::chars_format::fixed, 6);
    return end;
  }
  return write_scaled6(buf, negative, static_cast<std::uint64_t>(r));
}

}  // namespace mot3d::io::detail
