#include "leverarm/core/findings.hpp"

namespace leverarm {

char const* name(FindingKind kind) {
  switch (kind) {
    case FindingKind::undetermined:
      return "undetermined";
    case FindingKind::not_converged:
      return "not_converged";
    case FindingKind::not_placed:
      return "not_placed";
    case FindingKind::weak_tilt:
      return "weak_tilt";
    case FindingKind::uncontrolled:
      return "uncontrolled";
    case FindingKind::many_outliers:
      return "many_outliers";
    case FindingKind::poorly_controlled:
      return "poorly_controlled";
    case FindingKind::snooping_stopped:
      return "snooping_stopped";
    case FindingKind::too_large:
      return "too_large";
  }
  return "?";
}

}  // namespace leverarm
