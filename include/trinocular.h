/**
 * @file trinocular.h
 * @brief Umbrella header of trinocular: include this one.
 *
 * trinocular implements the three-view geometry of J. Ponce, M. Hebert and
 * M. Trager, "Trinocular Geometry Revisited" (hal-01152348; "PHT" in the docs),
 * and network calibration after J. Courchay, A. Dalalyan, R. Keriven and P. Sturm,
 * "On Camera Calibration with Linear Programming and Loop Constraint
 * Linearization" ("CDKS").
 */
#ifndef TRINOCULAR_H
#define TRINOCULAR_H

#include "trinocular/common.h"
#include "trinocular/geometry.h"
#include "trinocular/model.h"
#include "trinocular/scene.h"
#include "trinocular/isa.h"
#include "trinocular/residual.h"
#include "trinocular/lm.h"
#include "trinocular/estimate.h"
#include "trinocular/triangulate.h"
#include "trinocular/ba.h"
#include "trinocular/two_view.h"
#include "trinocular/network.h"
#include "trinocular/abi.h"

#endif
