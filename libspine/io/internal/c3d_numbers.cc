#include "io/internal/c3d_numbers.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace spine::c3d {
namespace {

constexpr int kVaxExponentBias = 128;  // value = 0.1f (binary) * 2^(e - 128)
constexpr std::uint32_t kFractionBits = 23;
constexpr std::uint32_t kFractionMask = (1u << kFractionBits) - 1;

std::uint32_t ReadU32(const unsigned char* p, bool big_endian) {
  if (big_endian) {
    return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 |
           std::uint32_t{p[3]};
  }
  return std::uint32_t{p[3]} << 24 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[1]} << 8 |
         std::uint32_t{p[0]};
}

void WriteU32(std::uint32_t v, bool big_endian, unsigned char* p) {
  for (int i = 0; i < 4; ++i) {
    const int shift = big_endian ? 24 - 8 * i : 8 * i;
    p[i] = static_cast<unsigned char>((v >> shift) & 0xffu);
  }
}

float FloatOfBits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::uint32_t BitsOfFloat(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

double VaxToDouble(std::uint32_t bits) {
  const bool negative = (bits >> 31) != 0;
  const int exponent = static_cast<int>((bits >> kFractionBits) & 0xffu);
  const std::uint32_t fraction = bits & kFractionMask;
  if (exponent == 0) return negative ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  // 0.1fff... (binary) = 0.5 + f / 2^24.
  const double mantissa = 0.5 + static_cast<double>(fraction) / static_cast<double>(1u << 24);
  const double value = std::ldexp(mantissa, exponent - kVaxExponentBias);
  return negative ? -value : value;
}

std::uint32_t FloatToVax(float value) {
  if (value == 0.0f) return 0;
  int exponent2 = 0;
  // value = m * 2^exponent2 with 0.5 <= |m| < 1: exactly VAX's 0.1fff form.
  const double m = std::frexp(static_cast<double>(std::fabs(value)), &exponent2);
  int exponent = exponent2 + kVaxExponentBias;
  if (exponent > 255) {
    throw std::invalid_argument("C3D: " + std::to_string(value) + " is beyond the VAX F range");
  }
  if (exponent < 1) return 0;  // below VAX's smallest, 2^-128
  // A float's 24 significant bits fit the 24 of VAX F exactly.
  const auto significand = static_cast<std::uint32_t>(std::ldexp(m, 24));  // in [2^23, 2^24)
  const std::uint32_t fraction = significand & kFractionMask;
  const std::uint32_t sign = value < 0.0f ? 1u : 0u;
  return sign << 31 | static_cast<std::uint32_t>(exponent) << kFractionBits | fraction;
}

}  // namespace

std::uint16_t ReadU16(const unsigned char* p, C3dProcessor processor) {
  if (processor == C3dProcessor::kMips) return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
  return static_cast<std::uint16_t>(p[1] << 8 | p[0]);
}

std::int16_t ReadI16(const unsigned char* p, C3dProcessor processor) {
  const std::uint16_t u = ReadU16(p, processor);
  return static_cast<std::int16_t>(u >= 0x8000u ? static_cast<int>(u) - 0x10000 : u);
}

double ReadFloat(const unsigned char* p, C3dProcessor processor) {
  switch (processor) {
    case C3dProcessor::kIntel:
      return FloatOfBits(ReadU32(p, false));
    case C3dProcessor::kMips:
      return FloatOfBits(ReadU32(p, true));
    case C3dProcessor::kDec: {
      // First word (bytes 0-1) holds the sign, exponent and high fraction.
      const std::uint32_t high = std::uint32_t{p[1]} << 8 | p[0];
      const std::uint32_t low = std::uint32_t{p[3]} << 8 | p[2];
      return VaxToDouble(high << 16 | low);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void WriteU16(std::uint16_t value, C3dProcessor processor, unsigned char* p) {
  const auto high = static_cast<unsigned char>(value >> 8);
  const auto low = static_cast<unsigned char>(value & 0xffu);
  if (processor == C3dProcessor::kMips) {
    p[0] = high;
    p[1] = low;
  } else {
    p[0] = low;
    p[1] = high;
  }
}

void WriteFloat(double value, C3dProcessor processor, unsigned char* p) {
  if (!std::isfinite(value) || std::fabs(value) > std::numeric_limits<float>::max()) {
    throw std::invalid_argument("C3D: " + std::to_string(value) + " is not a finite float");
  }
  const auto f = static_cast<float>(value);
  switch (processor) {
    case C3dProcessor::kIntel:
      WriteU32(BitsOfFloat(f), false, p);
      return;
    case C3dProcessor::kMips:
      WriteU32(BitsOfFloat(f), true, p);
      return;
    case C3dProcessor::kDec: {
      const std::uint32_t bits = FloatToVax(f);
      WriteU16(static_cast<std::uint16_t>(bits >> 16), processor, p);
      WriteU16(static_cast<std::uint16_t>(bits & 0xffffu), processor, p + 2);
      return;
    }
  }
}

}  // namespace spine::c3d
