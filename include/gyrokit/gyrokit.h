/** @file gyrokit.h  Umbrella header: includes every public gyrokit header. */
#ifndef GYROKIT_GYROKIT_H
#define GYROKIT_GYROKIT_H
#include "gyrokit/gk_common.h"
#include "gyrokit/fm.h"
#include "gyrokit/fm_track.h"
#include "gyrokit/frame.h"
#include "gyrokit/j1939.h"
#include "gyrokit/tfg.h"
#include "gyrokit/cvg.h"
#endif
