#include "robot/model.hpp"

namespace gaitcoach::robot {
namespace embedded {
extern const char* const kNaoUrdf;
}

const std::string& builtin_nao_urdf() {
  static const std::string text(embedded::kNaoUrdf);
  return text;
}

const RobotModel& builtin_nao_model() {
  // Loaded once; the model is immutable, so every thread may share it.
  static const RobotModel model = load_urdf_string(builtin_nao_urdf(), "builtin:nao.urdf", {});
  return model;
}

}  // namespace gaitcoach::robot
