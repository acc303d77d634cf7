// kinstack::sim: the simulator's base models and closed loop, for C++ programs (a firmware-in-the-
// loop test, a multi-rate loop) and for kinstack.sim, which runs them from Python. Link
// kinstack::sim (CMake: find_package(kinstack), target_link_libraries(... kinstack::sim)).
#pragma once

#include "kinstack/sim/base_plant.hpp"
#include "kinstack/sim/closed_loop.hpp"
#include "kinstack/sim/dynamics.hpp"
#include "kinstack/sim/engine_stepper.hpp"
#include "kinstack/sim/kinematic_bases.hpp"
#include "kinstack/sim/robot_plant.hpp"
