// The front door in one include: robots (a URDF arm, the paper's planar
// arms), learned models, innik::Solver, and the robot's forward kinematics.
//
//   auto solver = innik::Solver(innik::load_urdf("robots/panda.urdf"));
//   innik::Solutions s = solver.solve(pose, 10);
#pragma once

#include "innik/model/model.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/robot_solver.hpp"
#include "innik/solve/solutions.hpp"
