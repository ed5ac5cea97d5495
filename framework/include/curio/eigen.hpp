// SPDX-License-Identifier: MIT
// curio/eigen.hpp: Eigen's core, included the one way curio includes it.
//
// GCC 12 with -march=native on an AVX-512 machine warns "'__Y' may be used uninitialized"
// (at -O1: "is used uninitialized") hundreds of times from its own avx512fintrin.h (GCC bug
// 105593, fixed in GCC 13: the intrinsics' deliberate self-initialisation is not silenced
// once inlined into Eigen). The warning's location is that header, so it is silenced there
// alone, by including it first under the pragma; curio's own code keeps both warnings.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13 && defined(__AVX512F__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"  // the same, at -O1 (the sanitized build)
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include <Eigen/Core>
