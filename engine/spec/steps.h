// Whole numbers of physics steps: the one rule of tvsim/schedule.h (whole_multiple, one
// tolerance) for every period that must be a multiple of the time step (controllers'
// periods, the step bus) and for the number of steps of a run. The scene reader applies it
// with file:line errors; the run loop applies the same function to what it is given.
#pragma once

#include "tvsim/schedule.h"
#include "tvsim/source.h"

namespace tvsim {

// A period is a whole multiple of dt when period / dt is within this relative distance of
// an integer (a period written as 0.002 with dt = 0.0001 is 20 steps up to rounding).
constexpr double kStepMultipleTolerance = kStepTolerance;
// The most steps a run may take (duration / dt), and the largest period in steps.
constexpr double kMaxSteps = 1e12;

// Steps per period: 1 for period == 0 (every step); -1 when the period is not a positive
// whole multiple of dt (or dt is not positive, or the ratio is not finite or too large).
long period_steps(double period, double dt);

// Steps per period of a controller: period_steps(), or an InputError at `where` (the line
// of the period attribute when a scene gives one, else the controller's) when the period
// is not a positive whole multiple of dt. The one check of a controller's period: the
// scene reader and the run loop (for specs built in code) both call it.
long controller_period_steps(double period, double dt, const SourceLoc& where);

// Steps of a run: round(duration / dt); -1 when that is not finite or above kMaxSteps.
// 0 is possible (a duration below half a step): callers refuse it.
long step_count(double duration, double dt);

}  // namespace tvsim
