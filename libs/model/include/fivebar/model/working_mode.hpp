#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace fivebar::model {

/// Sign of +1 or -1 of cross(A_i - O_i, C - A_i) for one arm (DESIGN.md §2).
enum class ArmSign { Minus = -1, Plus = 1 };

/// Working mode of the two arms, written arm 1 then arm 2 (e.g. "-+", elbows out).
enum class WorkingMode { MinusMinus, MinusPlus, PlusMinus, PlusPlus };

inline constexpr std::array<WorkingMode, 4> kAllWorkingModes{
    WorkingMode::MinusMinus, WorkingMode::MinusPlus, WorkingMode::PlusMinus, WorkingMode::PlusPlus};

/// Sign of arm 1 (index 0) or arm 2 (index 1) in a working mode.
constexpr ArmSign arm_sign(WorkingMode mode, int arm) {
  const bool first_plus = mode == WorkingMode::PlusMinus || mode == WorkingMode::PlusPlus;
  const bool second_plus = mode == WorkingMode::MinusPlus || mode == WorkingMode::PlusPlus;
  return (arm == 0 ? first_plus : second_plus) ? ArmSign::Plus : ArmSign::Minus;
}

/// The working mode made of two arm signs.
constexpr WorkingMode make_working_mode(ArmSign arm1, ArmSign arm2) {
  if (arm1 == ArmSign::Minus) {
    return arm2 == ArmSign::Minus ? WorkingMode::MinusMinus : WorkingMode::MinusPlus;
  }
  return arm2 == ArmSign::Minus ? WorkingMode::PlusMinus : WorkingMode::PlusPlus;
}

/// "--", "-+", "+-" or "++".
constexpr std::string_view to_string(WorkingMode mode) {
  switch (mode) {
    case WorkingMode::MinusMinus:
      return "--";
    case WorkingMode::MinusPlus:
      return "-+";
    case WorkingMode::PlusMinus:
      return "+-";
    case WorkingMode::PlusPlus:
      return "++";
  }
  return "??";
}

/// Parses "--", "-+", "+-" or "++"; nullopt for anything else.
constexpr std::optional<WorkingMode> parse_working_mode(std::string_view text) {
  for (const WorkingMode mode : kAllWorkingModes) {
    if (to_string(mode) == text) return mode;
  }
  return std::nullopt;
}

}  // namespace fivebar::model
