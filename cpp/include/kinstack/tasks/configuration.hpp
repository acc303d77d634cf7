// Deprecated header: the task is kinstack::tasks::Posture (kinstack/tasks/posture.hpp) since 0.1;
// this header and the alias tasks::Configuration go in the next release.
#pragma once

#include "kinstack/tasks/posture.hpp"
