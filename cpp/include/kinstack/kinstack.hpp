// Umbrella header: the whole public C++ API of kinstack.
#pragma once

#include "kinstack/base_axes.hpp"
#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/kinematics.hpp"
#include "kinstack/kinematics_data.hpp"
#include "kinstack/robot.hpp"
#include "kinstack/robot_model.hpp"
#include "kinstack/rotation.hpp"
