// avolCore.h: common definitions of the AttributedVolume ray-casting core (namespace avol).
//
// The core is plain C++17 + GLM: no VTK type crosses into it. The VTK layer (Mapper/) turns the
// pipeline's state into the plain structs declared in avolFrame.h and calls avol::RenderFrame.
#ifndef avolCore_h
#define avolCore_h

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

/// For the few helpers of the per-sample loop that must be inlined whatever the compiler's
/// size heuristics say.
#if defined(__GNUC__)
#define AVOL_INLINE inline __attribute__((always_inline))
#else
#define AVOL_INLINE inline
#endif
/// For a rare path kept out of a hot loop (the loop's registers stay its own).
#if defined(__GNUC__)
#define AVOL_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define AVOL_NOINLINE __declspec(noinline)
#else
#define AVOL_NOINLINE
#endif

namespace avol
{
using dvec3 = glm::dvec3;
using vec3 = glm::vec3;
using dmat4 = glm::dmat4;
using dmat3 = glm::dmat3;
using index_t = std::ptrdiff_t;

/// An index-space gradient at most this fraction of the gray range (or of the label indicator's
/// unit step) per voxel is zero: the rounding noise of a flat or symmetric neighbourhood, whose
/// normal falls back to the viewing direction. For gray values the bound is also at most this
/// fraction of the largest magnitude among the values the gradient comes from (FlatBound).
constexpr double kFlatGradient = 1e-5;
} // namespace avol

#endif
