// The tool tip's Jacobian from frames already computed (internal to control/): the callers that
// ran ForwardKinematics for the same q skip running it again.
#pragma once

#include "hrisim/control/robot_model.h"

namespace hrisim::control::detail {

/// The tip Jacobian (world frame, linear rows first) from the frames `data` holds, which the last
/// ForwardKinematics(model, data, q) computed; stored in data.tip_jacobian.
const Matrix6x7& TipJacobianFromFrames(ModelData& data);

}  // namespace hrisim::control::detail
