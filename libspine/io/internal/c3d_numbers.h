#pragma once
// The 16-bit integers and 32-bit floats of a C3D file in its processor's
// format (internal to io/): Intel (little-endian, IEEE 754), DEC
// (little-endian integers, VAX F floats) and MIPS (big-endian, IEEE 754).
//
// VAX F float: the two 16-bit little-endian words are in the opposite order
// of an IEEE float's; in the 32-bit value (first word high) bit 31 is the
// sign, bits 30-23 the exponent e, bits 22-0 the fraction f, and the value
// is (0.5 + f / 2^24) * 2^(e - 128): the same bits read as IEEE are 4 times
// the value. e = 0 is zero (sign 0) or a reserved operand (sign 1, read as
// NaN); there are no infinities, NaNs or denormals.

#include <cstdint>

#include "io/c3d.h"

namespace spine::c3d {

/// A 16-bit word at `p` (2 bytes) as unsigned.
std::uint16_t ReadU16(const unsigned char* p, C3dProcessor processor);
/// A 16-bit word at `p` (2 bytes) as signed (two's complement).
std::int16_t ReadI16(const unsigned char* p, C3dProcessor processor);
/// A 32-bit float at `p` (4 bytes), as double; a VAX reserved operand is NaN.
double ReadFloat(const unsigned char* p, C3dProcessor processor);

/// Writes `value` (its 16 bits) at `p` (2 bytes).
void WriteU16(std::uint16_t value, C3dProcessor processor, unsigned char* p);
/// Writes `value` rounded to float at `p` (4 bytes). DEC: a float below the
/// VAX range (|value| < 2^-128) is written as 0.
/// @throws std::invalid_argument if `value` is not finite, or beyond the
/// VAX range (1.7e38) for DEC.
void WriteFloat(double value, C3dProcessor processor, unsigned char* p);

}  // namespace spine::c3d
