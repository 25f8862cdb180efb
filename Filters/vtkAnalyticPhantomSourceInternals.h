// vtkAnalyticPhantomSourceInternals.h: C++-only access to the exact scene behind a
// vtkAnalyticPhantomSource, for the mapper's accuracy tests and benchmarks. Not wrapped, not
// installed (it exposes the plain core types of avolPhantom.h, from Mapper/Core).
//
// @code
//   #include "vtkAnalyticPhantomSourceInternals.h"
//   const avol::phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(source);
//   avol::phantom::Hit hit;
//   scene->FirstHit(origin, dir, 0.0, tmax, hit);
// @endcode
#ifndef vtkAnalyticPhantomSourceInternals_h
#define vtkAnalyticPhantomSourceInternals_h

#include "avolPhantom.h"
#include "vtkAnalyticPhantomSource.h"

#include <string>

struct VTKATTRIBUTEDVOLUME_EXPORT vtkAnalyticPhantomSourceAccess
{
  /// The scene exactly as the source voxelizes it now (world coordinates, manual-helix tube
  /// radii resolved against the current spacing). nullptr, with a vtkErrorMacro on the source,
  /// if a parameter is invalid. Owned by the source; valid until the source is next modified.
  static const avol::phantom::Scene* GetScene(vtkAnalyticPhantomSource* source);
  /// Same without the error: `problem` receives what is wrong (empty if valid).
  static const avol::phantom::Scene* GetScene(vtkAnalyticPhantomSource* source,
    std::string* problem);
  /// The grid of the source's output (Dimensions, Spacing, Origin, DirectionMatrix).
  static avol::phantom::Grid GetGrid(vtkAnalyticPhantomSource* source);
  /// The voxelization options the source uses (without progress and abort callbacks).
  static avol::phantom::VoxelizeOptions GetVoxelizeOptions(vtkAnalyticPhantomSource* source);
};

#endif
// VTK-HeaderTest-Exclude: vtkAnalyticPhantomSourceInternals.h
