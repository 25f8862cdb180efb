// avolCore.h: common definitions of the AttributedVolume ray-casting core (namespace avol).
//
// The core is plain C++17 + GLM: no VTK type crosses into it. The VTK layer (Mapper/) turns the
// pipeline's state into the plain structs declared in avolFrame.h and calls avol::RenderFrame.
#ifndef avolCore_h
#define avolCore_h

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

namespace avol
{
using dvec3 = glm::dvec3;
using vec3 = glm::vec3;
using dmat4 = glm::dmat4;
using dmat3 = glm::dmat3;
using index_t = std::ptrdiff_t;
} // namespace avol

#endif
