/* armsim: a lumped-element pneumatic continuum arm (Octarm VI and its sections),
 * simulated and rendered, as a C library. Link with `pkg-config --cflags --libs armsim`.
 *
 *   common.h   version, errors, memory, threading and units: the rules of the whole API
 *   params.h   parameter documents: presets, worlds, keys
 *   model.h    the constant model, the mutable data of a run, their names
 *   sim.h      stepping, trajectories, steady states, inverse statics, modes
 *   world.h    loads, obstacles and free objects of a run
 *   render.h   frames to memory
 *   control.h  closed loops: built-in controllers or a callback along a path
 *
 * The model's equations and parameters: docs/model.md and docs/parameters.md of the
 * source, and armsim(1). */
#ifndef ARMSIM_ARMSIM_H
#define ARMSIM_ARMSIM_H

#include "common.h"
#include "params.h"
#include "model.h"
#include "sim.h"
#include "world.h"
#include "render.h"
#include "control.h"

#endif
