#include "anatomy/level.h"

#include <stdexcept>

namespace spine {

std::string LevelName(Level level) {
  if (level < 0 || level >= kNumVertebrae) throw std::logic_error("LevelName: level out of range");
  return level < 12 ? "T" + std::to_string(level + 1) : "L" + std::to_string(level - 11);
}

std::optional<Level> ParseLevel(std::string_view name) {
  for (Level level = 0; level < kNumVertebrae; ++level) {
    if (name == LevelName(level)) return level;
  }
  return std::nullopt;
}

std::string JointName(int joint) { return LevelName(joint) + "-" + LevelName(joint + 1); }

std::optional<int> ParseJoint(std::string_view name) {
  for (int joint = 0; joint < kNumJoints; ++joint) {
    if (name == JointName(joint)) return joint;
  }
  return std::nullopt;
}

}  // namespace spine
