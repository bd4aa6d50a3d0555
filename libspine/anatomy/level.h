#pragma once
// Vertebral levels T1..L5 and the functional units between them.

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace spine {

/// Number of modelled vertebrae, T1..L5.
inline constexpr int kNumVertebrae = 17;
/// Number of functional units (intervertebral joints) T1-T2 .. L4-L5.
inline constexpr int kNumJoints = kNumVertebrae - 1;

/// Vertebra index: 0 = T1 (most cephalad) .. 16 = L5 (most caudal).
using Level = int;

/// "T1".."T12", "L1".."L5". Precondition: 0 <= level < kNumVertebrae.
std::string LevelName(Level level);

/// Inverse of LevelName; nullopt for an unknown name.
std::optional<Level> ParseLevel(std::string_view name);

/// Functional unit j joins the superior vertebra j and the inferior vertebra
/// j + 1; its name is "T1-T2" for j = 0 .. "L4-L5" for j = 15.
std::string JointName(int joint);

/// Inverse of JointName; nullopt for an unknown name.
std::optional<int> ParseJoint(std::string_view name);

/// True for T1..T12.
inline bool IsThoracic(Level level) { return level < 12; }

}  // namespace spine
