#include "mrtmp/common/arm_command.h"

namespace mrtmp {

const char* ExecStatusName(ExecStatus status) {
  switch (status) {
    case ExecStatus::kDone:
      return "done";
    case ExecStatus::kRejected:
      return "rejected";
    case ExecStatus::kAborted:
      return "aborted";
  }
  return "?";
}

}  // namespace mrtmp
