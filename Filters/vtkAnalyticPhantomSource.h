/**
 * @class   vtkAnalyticPhantomSource
 * @brief   analytic phantom volumes (gray values + labels) with exact ground truth
 *
 * vtkAnalyticPhantomSource produces a vtkImageData with two point arrays: gray values (active
 * scalars, name GrayArrayName, default "Intensity") and labels (name LabelArrayName, default
 * "Labels"). The phantom is a list of shapes in world (physical) coordinates applied in
 * painter's order: a later shape overwrites an earlier one; the background has label 0 and
 * level BackgroundLevel.
 *
 * Gray value of a voxel = sum_k level_k * coverage_k, the partial-volume coverage of the voxel
 * box by each shape, estimated with Supersampling^3 stratified samples (only near boundaries),
 * then an optional Gaussian point-spread function (PSFSigma, in voxels along each index axis)
 * and seeded Gaussian noise (NoiseStdDev, Seed; the noise of a voxel does not depend on the
 * extent requested nor on the thread count). Label of a voxel = the shape at its centre. In
 * Manual mode every gray value is ManualGrayValue (labels only: the gray channel carries no
 * boundary). A manual helix (AddManualHelix) is voxelized as a one-voxel-thin 26-connected path
 * of voxels.
 *
 * The grid is Dimensions, Spacing, Origin and DirectionMatrix (row-major, as
 * vtkImageData::SetDirectionMatrix): physical = Origin + DirectionMatrix * (Spacing ⊙ ijk).
 * The source streams: it fills exactly the requested update extent.
 *
 * The exact truth is available for measuring a renderer: SignedDistance, Normal, LabelAt,
 * LevelAt, IntersectRay (closed form for quadrics and boxes, bracketed to 1e-12 for torus and
 * helix tube). C++ code can reach the underlying avol::phantom::Scene through
 * vtkAnalyticPhantomSourceAccess (vtkAnalyticPhantomSourceInternals.h).
 *
 * Presets build the phantoms of the accuracy benchmark (Testing/ACCURACY.md): they replace the
 * shapes, keep the grid and the other settings, and size things in voxels (one voxel = the
 * smallest spacing), centred at index Dimensions/2 + (0.31, -0.17, 0.43) and oriented with the
 * grid's (orthonormalized) direction matrix. They are made for 64^3 grids (the default).
 *
 * Invalid parameters (radius <= 0, dimensions < 1, spacing <= 0, singular direction matrix,
 * Supersampling < 1, a label that does not fit the label type, ...) make the request fail with
 * a vtkErrorMacro naming the problem, and leave the output empty.
 */
#ifndef vtkAnalyticPhantomSource_h
#define vtkAnalyticPhantomSource_h

#include "vtkAttributedVolumeModule.h" // For export macro
#include "vtkImageAlgorithm.h"

#include <memory> // For std::unique_ptr
#include <string> // For std::string

class VTKATTRIBUTEDVOLUME_EXPORT vtkAnalyticPhantomSource : public vtkImageAlgorithm
{
public:
  static vtkAnalyticPhantomSource* New();
  vtkTypeMacro(vtkAnalyticPhantomSource, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The grid. Dimensions default 64^3, Spacing 1, Origin 0, DirectionMatrix identity (9
   * doubles, row-major).
   */
  vtkSetVector3Macro(Dimensions, int);
  vtkGetVector3Macro(Dimensions, int);
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  vtkSetVector3Macro(Origin, double);
  vtkGetVector3Macro(Origin, double);
  vtkSetVectorMacro(DirectionMatrix, double, 9);
  vtkGetVectorMacro(DirectionMatrix, double, 9);
  ///@}

  ///@{
  /**
   * Scalar type of the gray values: VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT, VTK_SHORT,
   * VTK_FLOAT (default) or VTK_DOUBLE. Integer types round to nearest and clamp.
   */
  vtkSetMacro(GrayScalarType, int);
  vtkGetMacro(GrayScalarType, int);
  void SetGrayScalarTypeToUnsignedChar() { this->SetGrayScalarType(VTK_UNSIGNED_CHAR); }
  void SetGrayScalarTypeToUnsignedShort() { this->SetGrayScalarType(VTK_UNSIGNED_SHORT); }
  void SetGrayScalarTypeToShort() { this->SetGrayScalarType(VTK_SHORT); }
  void SetGrayScalarTypeToFloat() { this->SetGrayScalarType(VTK_FLOAT); }
  void SetGrayScalarTypeToDouble() { this->SetGrayScalarType(VTK_DOUBLE); }
  ///@}

  ///@{
  /**
   * Scalar type of the labels: VTK_UNSIGNED_CHAR (default) or VTK_UNSIGNED_SHORT.
   */
  vtkSetMacro(LabelScalarType, int);
  vtkGetMacro(LabelScalarType, int);
  void SetLabelScalarTypeToUnsignedChar() { this->SetLabelScalarType(VTK_UNSIGNED_CHAR); }
  void SetLabelScalarTypeToUnsignedShort() { this->SetLabelScalarType(VTK_UNSIGNED_SHORT); }
  ///@}

  ///@{
  /**
   * Names of the gray (active scalars) and label point arrays.
   */
  vtkSetStdStringFromCharMacro(GrayArrayName);
  vtkGetCharFromStdStringMacro(GrayArrayName);
  vtkSetStdStringFromCharMacro(LabelArrayName);
  vtkGetCharFromStdStringMacro(LabelArrayName);
  ///@}

  ///@{
  /**
   * n: n^3 stratified samples per voxel near a boundary (default 4). 1 = point sampling.
   */
  vtkSetMacro(Supersampling, int);
  vtkGetMacro(Supersampling, int);
  ///@}

  ///@{
  /**
   * Standard deviation of the Gaussian PSF along each index axis, in voxels (default 0: none).
   */
  vtkSetVector3Macro(PSFSigma, double);
  vtkGetVector3Macro(PSFSigma, double);
  void SetPSFSigma(double sigma) { this->SetPSFSigma(sigma, sigma, sigma); }
  ///@}

  ///@{
  /**
   * Additive Gaussian noise (default 0: none) and its seed (default 0).
   */
  vtkSetMacro(NoiseStdDev, double);
  vtkGetMacro(NoiseStdDev, double);
  vtkSetMacro(Seed, vtkTypeUInt64);
  vtkGetMacro(Seed, vtkTypeUInt64);
  ///@}

  ///@{
  /**
   * Manual mode (default off): labels only; every gray value is ManualGrayValue (default 100),
   * with no PSF and no noise.
   */
  vtkSetMacro(Manual, bool);
  vtkGetMacro(Manual, bool);
  vtkBooleanMacro(Manual, bool);
  vtkSetMacro(ManualGrayValue, double);
  vtkGetMacro(ManualGrayValue, double);
  ///@}

  ///@{
  /**
   * Radius, in voxels (smallest spacing), of the tube that is the ground truth of a manual
   * helix (default 0.5: the half width of the one-voxel path).
   */
  vtkSetMacro(ManualHelixTubeRadius, double);
  vtkGetMacro(ManualHelixTubeRadius, double);
  ///@}

  ///@{
  /**
   * Level of the background (label 0), default 0.
   */
  vtkSetMacro(BackgroundLevel, double);
  vtkGetMacro(BackgroundLevel, double);
  ///@}

  ///@{
  /**
   * Threads used to voxelize; 0 (default) = all cores. The output does not depend on it.
   */
  vtkSetMacro(NumberOfThreads, int);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * Shapes, in world coordinates, appended in painter's order. Each returns the index of the
   * new shape. Rotations are given as angles in degrees about the fixed world x, then y, then
   * z axes (R = Rz Ry Rx).
   */
  int AddSphere(int label, double level, double cx, double cy, double cz, double radius);
  int AddEllipsoid(int label,
    double level,
    const double center[3],
    const double radii[3],
    const double rotationXYZDegrees[3]);
  int AddTorus(int label,
    double level,
    const double center[3],
    const double axis[3],
    double majorRadius,
    double minorRadius);
  int AddBox(int label,
    double level,
    const double center[3],
    const double halfSizes[3],
    const double rotationXYZDegrees[3]);
  /**
   * The region on the side of the plane opposite to its normal: dot(p - point, normal) <= 0.
   */
  int AddHalfSpace(int label, double level, const double point[3], const double normal[3]);
  /**
   * Tube of radius tubeRadius around a helix along the world z axis: centre of its axis at
   * `center`, starting on the +x side, rising `pitch` per turn, round end caps. (Orient the
   * grid with the DirectionMatrix, or use AddOrientedHelixTube, for another axis.)
   */
  int AddHelixTube(int label,
    double level,
    const double center[3],
    double helixRadius,
    double pitch,
    double turns,
    double tubeRadius);
  int AddOrientedHelixTube(int label,
    double level,
    const double center[3],
    const double axis[3],
    double helixRadius,
    double pitch,
    double turns,
    double tubeRadius);
  /**
   * The same helix as a one-voxel-thin 26-connected voxel path (labels only, no partial
   * volume). Its ground truth is the tube of radius ManualHelixTubeRadius voxels around the
   * curve. The pitch should be at least 3 voxels (turns must not touch).
   */
  int AddManualHelix(int label,
    double level,
    const double center[3],
    double helixRadius,
    double pitch,
    double turns);
  void RemoveAllShapes();
  int GetNumberOfShapes();
  ///@}

  ///@{
  /**
   * Presets of the accuracy benchmark (object label 1, level 200 on background 0 unless told).
   * Sphere: radius in voxels. NestedShells: concentric spheres of radius 24, 16, 8 voxels,
   * labels 1, 2, 3, levels 80, 160, 240. Torus: R = 22, r = 6 voxels, axis along the grid's k
   * axis. ObliquePlane: half-space through the centre with normal (1, 2, 3)/sqrt(14) in the
   * grid frame. Helix: radius 16, pitch 12, 3 turns, tube radius in voxels (down to 0.5).
   * ManualHelix: the same curve as a one-voxel path (and turns Manual on). Ellipsoid: radii
   * (20, 13, 8) voxels turned by (30, 45, 60) degrees.
   */
  void SetPresetToSphere(double radiusVoxels);
  void SetPresetToNestedShells();
  void SetPresetToTorus();
  void SetPresetToObliquePlane();
  void SetPresetToHelix(double tubeRadiusVoxels);
  void SetPresetToManualHelix();
  void SetPresetToEllipsoid();
  ///@}

  ///@{
  /**
   * Exact ground truth of the current shapes (world coordinates). SignedDistance: negative
   * inside the region whose label is `label`; +inf if no shape has that label. Normal: outward
   * unit normal of that region at its closest surface point. These report an error and return
   * NaN / 0 when the parameters are invalid.
   */
  double SignedDistance(const double p[3], int label);
  void Normal(const double p[3], int label, double n[3]);
  int LabelAt(const double p[3]);
  double LevelAt(const double p[3]);
  ///@}

  ///@{
  /**
   * First entry, for t in [0, tmax], of the ray origin + t * normalize(direction) into a
   * region with a non-zero label (IntersectRay) or with the given label
   * (IntersectRayWithLabel). Returns 1 on a hit and fills
   * result = {t, label, px, py, pz, nx, ny, nz}; t = 0 if the origin is inside already.
   */
  int IntersectRay(const double origin[3],
    const double direction[3],
    double tmax,
    double result[8]);
  int IntersectRayWithLabel(const double origin[3],
    const double direction[3],
    double tmax,
    int label,
    double result[8]);
  ///@}

protected:
  vtkAnalyticPhantomSource();
  ~vtkAnalyticPhantomSource() override;

  int RequestInformation(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Dimensions[3];
  double Spacing[3];
  double Origin[3];
  double DirectionMatrix[9];
  int GrayScalarType;
  int LabelScalarType;
  std::string GrayArrayName;
  std::string LabelArrayName;
  int Supersampling;
  double PSFSigma[3];
  double NoiseStdDev;
  vtkTypeUInt64 Seed;
  bool Manual;
  double ManualGrayValue;
  double ManualHelixTubeRadius;
  double BackgroundLevel;
  int NumberOfThreads;

private:
  vtkAnalyticPhantomSource(const vtkAnalyticPhantomSource&) = delete;
  void operator=(const vtkAnalyticPhantomSource&) = delete;

  struct vtkInternals;
  std::unique_ptr<vtkInternals> Internals;
  friend struct vtkAnalyticPhantomSourceAccess;
};

#endif
