/**
 * @class   vtkAttributedVolumeMapper
 * @brief   CPU ray casting of labelled volumes with subvoxel object boundaries
 *
 * Renders the objects of a segmented (labelled) CT/MR volume as shaded opaque or transparent
 * surfaces, with the method of Tiede, Schiemann and Hoehne, "High Quality Rendering of Attributed
 * Volume Data" (IEEE Visualization 1998), the VOXEL-MAN ray caster:
 *  - rays are cast in floating point through the volume (any vtkImageData: origin, anisotropic
 *    or negative spacing, direction matrix, and the vtkVolume's matrix);
 *  - at every sample the gray value is interpolated (trilinear or cubic B-spline) and the sample
 *    is *reclassified*: each distinct label of its 2x2x2 neighbourhood is tested once against
 *    the intensity range of its object in the vtkAttributedObjectTable (manually segmented
 *    objects: against their interpolated label indicator);
 *  - where the ray enters an object the surface is located between the two samples (linear
 *    interpolation, bisection or Illinois regula falsi to a tolerance) and shaded with the
 *    gray-level gradient at that subvoxel point, with the renderer's lights.
 * The classical discrete scan-conversion (voxel DDA, nearest label) and point sampling of the
 * nearest label are available for comparison (SetRenderModeToVoxelDDA, ...PointNearest).
 *
 * Input: port 0, a vtkImageData with a gray-value point array (input array 0, default: the active
 * scalars) and an integer label point array (default: the array named "Labels"); or the label map
 * as its own vtkImageData on the same grid on port 1 (SetLabelMapConnection). Arrays are read in
 * place for gray types unsigned char, short, unsigned short and float and label types unsigned
 * char, unsigned short, short and int; other types are converted once per data change. A NaN
 * gray value belongs to no object. Interpolation that meets an infinite gray value mostly gives
 * NaN (inf - inf), so a region of infinite values is in effect not drawn: mark one with a large
 * finite value instead.
 *
 * The image is drawn into the render window with a depth per pixel, so opaque geometry and the
 * volume hide each other correctly; rays stop at geometry already in the depth buffer (that of
 * a render pass's own framebuffer, e.g. vtkSSAOPass, where one is bound). Translucent geometry
 * is drawn before volumes, and the volume over it; with vtkRenderer's depth peeling for volumes
 * too (the volume is not peeled: it is rendered once, after the peeling).
 * RenderToImage() renders without OpenGL into a vtkImageData with the point arrays "Color",
 * "Position", "Normal", "Label" and "Depth".
 *
 * The renderer's lights (directional, positional, spot, with attenuation) shade the surfaces,
 * optionally with shadows. The mapper's clipping planes (with their vtkImplicitFunction
 * transform, if linear) and vtkVolumeMapper's cropping regions cut the volume; cut faces show
 * the objects' colours, shaded with the cutting plane's normal.
 *
 * The mapper draws surfaces: the objects' surfaces composited front to back, which is
 * vtkVolumeMapper's COMPOSITE_BLEND; other blend modes (maximum intensity, additive, ...) are
 * refused with an error.
 *
 * The object table takes the place of the vtkVolume's vtkVolumeProperty, which the mapper does
 * not read: colours, opacities and materials are the table's (SetColor, SetOpacity,
 * SetMaterial; ambient 1, diffuse 0, specular 0 draws an object unlit), the surfaces are always
 * shaded, and the interpolation is SetInterpolation's. A property's transfer functions, Shade
 * and InterpolationType change nothing (Shade in particular defaults to off in VTK, where a
 * surface renderer has no use for it).
 *
 * Rendering is multi-threaded with vtkSMPTools over image tiles; the image does not depend on
 * the number of threads. Progress events are sent during a frame and
 * vtkRenderWindow::SetAbortRender / SetAbortExecute stop it. A frame after a change of the data
 * first reads the changed arrays (their value ranges, a conversion where the type needs one)
 * and rebuilds the acceleration structures: these report the first half of its progress (the
 * arrays up to 0.1, the macro-cells' scan up to 0.34, their activation for the table up to
 * 0.38, the objects' gray ranges up to 0.5) and stop at SetAbortExecute (not at the window's
 * abort, which would drop the rebuild at every interactive frame); the next frame then goes on
 * from the step that was stopped: it reads all the changed arrays again, or scans again, or
 * (stopped in the activation or the gray ranges) keeps the scan. A frame after a change of the
 * table alone reports the activation (and the gray ranges, where the labels that are objects
 * changed) the same way, up to 0.5. The
 * rebuild reports from the calling thread while vtkSMPTools' workers go on (with VTK's
 * STDThread backend, whose calling thread only waits, its work is started from a helper thread
 * and the calling thread reports meanwhile): ProgressEvent observers must not render.
 *
 * @sa vtkAttributedObjectTable vtkAnalyticPhantomSource
 */
#ifndef vtkAttributedVolumeMapper_h
#define vtkAttributedVolumeMapper_h

#include "vtkAttributedVolumeModule.h" // for export macro
#include "vtkVolumeMapper.h"

#include <memory> // for std::unique_ptr
#include <string> // for ClassificationArrayNames

class vtkAttributedObjectTable;
class vtkImageData;
class vtkRenderer;
class vtkVolume;

class VTKATTRIBUTEDVOLUME_EXPORT vtkAttributedVolumeMapper : public vtkVolumeMapper
{
public:
  static vtkAttributedVolumeMapper* New();
  vtkTypeMacro(vtkAttributedVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The objects: label -> intensity range, colour, material. Required.
  void SetObjectTable(vtkAttributedObjectTable* table);
  vtkGetObjectMacro(ObjectTable, vtkAttributedObjectTable);
  ///@}

  ///@{
  /**
   * The label map: by default the point array named LabelArrayName ("Labels") of the input; or
   * a second vtkImageData on the same grid connected here (its array LabelArrayName if present,
   * else its active scalars).
   */
  void SetLabelMapConnection(vtkAlgorithmOutput* output);
  /// Whether a VTK data type can hold a label map (any integer type; the label values themselves
  /// must lie in the range of a 32-bit int, which the Label image reports them in). Values may
  /// be sparse: a map whose values span more than 2^24 is read as their ranks among its distinct
  /// values (at most 2^24 of them), in further passes over a changed map (on the frame's
  /// threads, reported and stoppable like the others).
  static bool IsLabelType(int vtkDataType);
  void SetLabelMapData(vtkImageData* labels);
  vtkSetStringMacro(LabelArrayName);
  vtkGetStringMacro(LabelArrayName);
  /// Gray values: the point array of this name; else (nullptr, the default) the array that
  /// vtkVolumeMapper's scalar mode selects (SetScalarModeToUsePointFieldData and
  /// SelectScalarArray; cell data is refused), else input array 0 (SetInputArrayToProcess),
  /// by default the active point scalars.
  vtkSetStringMacro(GrayArrayName);
  vtkGetStringMacro(GrayArrayName);
  ///@}

  ///@{
  /**
   * Multi-modality (paper §2.5.1): further classification volumes 1..3 on the same grid, e.g.
   * bone classified from CT and soft tissue from MR. An object names its volume with
   * vtkAttributedObjectTable::SetClassificationVolume (0: the gray values above); its range and
   * its surface's gradient are taken in that volume. Volume v is the point array named
   * SetClassificationArrayName(v, name) of the input, or, when an image is connected with
   * SetClassificationVolumeConnection(v, ...) / SetClassificationVolumeData, that array (or its
   * active scalars) of the connected image, which must be on the input's grid. Per sample, each
   * volume referenced by the neighbourhood's objects is interpolated once.
   */
  void SetClassificationArrayName(int volume, const char* name);
  const char* GetClassificationArrayName(int volume) const;
  void SetClassificationVolumeConnection(int volume, vtkAlgorithmOutput* output);
  void SetClassificationVolumeData(int volume, vtkImageData* image);
  /// 1 + the highest volume given an array name or an image.
  int GetNumberOfClassificationVolumes();
  ///@}

  enum RenderModes
  {
    RECLASSIFY = 0,
    VOXEL_DDA = 1,
    POINT_NEAREST = 2
  };
  ///@{
  /// The paper's reclassification (default), or a classical mode for comparison.
  vtkSetClampMacro(RenderMode, int, RECLASSIFY, POINT_NEAREST);
  vtkGetMacro(RenderMode, int);
  void SetRenderModeToReclassify() { this->SetRenderMode(RECLASSIFY); }
  void SetRenderModeToVoxelDDA() { this->SetRenderMode(VOXEL_DDA); }
  void SetRenderModeToPointNearest() { this->SetRenderMode(POINT_NEAREST); }
  ///@}

  enum Interpolations
  {
    TRILINEAR = 0,
    CUBIC_BSPLINE = 1
  };
  ///@{
  /// Reconstruction of the gray values (default trilinear).
  vtkSetClampMacro(Interpolation, int, TRILINEAR, CUBIC_BSPLINE);
  vtkGetMacro(Interpolation, int);
  void SetInterpolationToTrilinear() { this->SetInterpolation(TRILINEAR); }
  void SetInterpolationToCubicBSpline() { this->SetInterpolation(CUBIC_BSPLINE); }
  ///@}

  enum SurfaceLocators
  {
    LOCATE_NONE = 0,
    LOCATE_LINEAR = 1,
    LOCATE_BISECTION = 2,
    LOCATE_ILLINOIS = 3
  };
  ///@{
  /**
   * How the surface is located between the last sample outside and the first inside: not at all
   * (the sample), linearly (paper §2.3), by bisection until |g - t| < epsilon (default), or by
   * Illinois regula falsi to the same tolerance.
   */
  vtkSetClampMacro(SurfaceLocator, int, LOCATE_NONE, LOCATE_ILLINOIS);
  vtkGetMacro(SurfaceLocator, int);
  void SetSurfaceLocatorToNone() { this->SetSurfaceLocator(LOCATE_NONE); }
  void SetSurfaceLocatorToLinear() { this->SetSurfaceLocator(LOCATE_LINEAR); }
  void SetSurfaceLocatorToBisection() { this->SetSurfaceLocator(LOCATE_BISECTION); }
  void SetSurfaceLocatorToIllinois() { this->SetSurfaceLocator(LOCATE_ILLINOIS); }
  ///@}

  ///@{
  /**
   * Attribute interpolation (paper §2.5) of manually segmented objects (and of overlap rule 3):
   * the binary label indicator interpolated trilinearly over the 2x2x2 neighbourhood (the
   * paper's; default), or by the cubic B-spline over 4x4x4 (its suggested extension:
   * smoother surfaces, but it shrinks objects thinner than about two voxels — a one-voxel
   * line's indicator peaks at (2/3)^2 < 0.5 and vanishes).
   */
  enum AttributeInterpolations
  {
    ATTRIBUTE_TRILINEAR = 0,
    ATTRIBUTE_CUBIC_BSPLINE
  };
  vtkSetClampMacro(AttributeInterpolation, int, ATTRIBUTE_TRILINEAR, ATTRIBUTE_CUBIC_BSPLINE);
  vtkGetMacro(AttributeInterpolation, int);
  void SetAttributeInterpolationToTrilinear() { this->SetAttributeInterpolation(ATTRIBUTE_TRILINEAR); }
  void SetAttributeInterpolationToCubicBSpline() { this->SetAttributeInterpolation(ATTRIBUTE_CUBIC_BSPLINE); }
  /**
   * The level of the interpolated indicator that bounds a manual object: 0.5 (default, the
   * paper's §2.5; two complementary manual objects then share one surface). The paper's fig. 16
   * renders a one-voxel 26-connected helix with the B-spline indicator and "a slightly lower
   * threshold to improve connectivity": e.g. 0.2 keeps such a path connected. In [0.05, 0.55].
   * Below 0.4213 = 1 - (5/6)^3 the B-spline indicator can exceed the threshold also in
   * interpolation cells none of whose 8 corners holds the object's label (its 4x4x4 support is
   * wider than the 2x2x2 neighbourhood, §2.2): there the manual objects of the whole 4x4x4 are
   * candidates, at the cost of reading its 64 labels at every sample that classifies.
   */
  virtual void SetAttributeThreshold(double); // clamped to [0.05, 0.55], NaN refused
  virtual double GetAttributeThresholdMinValue() { return 0.05; }
  virtual double GetAttributeThresholdMaxValue() { return 0.55; }
  vtkGetMacro(AttributeThreshold, double);
  ///@}

  ///@{
  /**
   * Epsilon of the surface location, as a fraction of the classification volume's scalar range
   * where the object's label is (the range of the values of the voxels holding it, without an
   * isolated spike's few 4^3 blocks, so that values far from the object, e.g. a no-data marker,
   * do not coarsen it and other objects do not change it; for label indicators: of 1). Must be
   * positive and finite (anything else is an error, and the value stays). Default 1e-3.
   */
  virtual void SetSurfaceTolerance(double);
  vtkGetMacro(SurfaceTolerance, double);
  /// Bound on the refinement steps of one surface. Default 30.
  vtkSetClampMacro(MaximumRefinementSteps, int, 0, 200);
  vtkGetMacro(MaximumRefinementSteps, int);
  ///@}

  enum GradientMethods
  {
    GRADIENT_ANALYTIC = 0,
    GRADIENT_CENTRAL_DIFFERENCES = 1,
    GRADIENT_BSPLINE = 2
  };
  ///@{
  /**
   * The surface normal: the gradient of the interpolant, interpolated central differences, or
   * (the default) the gradient of the cubic B-spline of the data at the surface point, which is
   * smooth and the most accurate (see the README's accuracy table).
   */
  vtkSetClampMacro(GradientMethod, int, GRADIENT_ANALYTIC, GRADIENT_BSPLINE);
  vtkGetMacro(GradientMethod, int);
  ///@}

  ///@{
  /**
   * Distance between samples along a ray, in world units, used when AutoAdjustSampleDistances
   * is off. With it on (the default) the distance is the pixel footprint at the volume, never
   * more than half the smallest voxel size (paper §2.4) and never less than 1/32 of it. Must be
   * positive and finite (anything else is an error, and the value stays).
   */
  virtual void SetSampleDistance(double);
  vtkGetMacro(SampleDistance, double);
  vtkSetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkGetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkBooleanMacro(AutoAdjustSampleDistances, vtkTypeBool);
  /// The sample distance of the last frame (world units).
  vtkGetMacro(LastSampleDistance, double);
  ///@}

  ///@{
  /**
   * Pixels per ray along each image axis in Render (1 = full resolution). With
   * AutoAdjustImageSampleDistance on (the default), while the render window asks for more
   * than one frame per second (an interactor sets its DesiredUpdateRate during interaction)
   * the mapper raises the image sample distance, up to MaximumImageSampleDistance, so that a
   * window frame takes about 90% of 1 / DesiredUpdateRate, from its own time per ray in its
   * previous frames and what the window's last frame spent beyond that work
   * (GetLastWindowOverhead; renders of the mapper in several renderers or volumes of one window
   * share the time by their pixels); the full-quality frame follows when the interaction stops
   * (StillUpdateRate). GetLastImageSampleDistance tells what the last frame used. Both are
   * clamped to [1, 16]; NaN is refused with an error (the value stays).
   */
  virtual void SetImageSampleDistance(double);
  virtual double GetImageSampleDistanceMinValue() { return 1.0; }
  virtual double GetImageSampleDistanceMaxValue() { return 16.0; }
  vtkGetMacro(ImageSampleDistance, double);
  vtkSetMacro(AutoAdjustImageSampleDistance, vtkTypeBool);
  vtkGetMacro(AutoAdjustImageSampleDistance, vtkTypeBool);
  vtkBooleanMacro(AutoAdjustImageSampleDistance, vtkTypeBool);
  virtual void SetMaximumImageSampleDistance(double);
  virtual double GetMaximumImageSampleDistanceMinValue() { return 1.0; }
  virtual double GetMaximumImageSampleDistanceMaxValue() { return 16.0; }
  vtkGetMacro(MaximumImageSampleDistance, double);
  vtkGetMacro(LastImageSampleDistance, double);
  /// Seconds the last frame of the render window the mapper last rendered in spent beyond the
  /// mapper's own work, its renders up to drawing their images (the window's StartEvent to its
  /// EndEvent: other renderers and props, drawing the images, the swap); 0 before such a frame
  /// (the window's first frame with the mapper started before it was observed).
  double GetLastWindowOverhead() const;
  ///@}

  ///@{
  /**
   * Picks the structure drawn at a display pixel of the renderer by the last Render: returns
   * its label (0 also where no structure was drawn, e.g. outside the viewport: GetPickedHit
   * tells; -1 if this renderer
   * has no frame of this mapper yet, if the last frame failed, if the mapper has no input any
   * more, if the renderer's last frame did not draw this volume (hidden, removed, culled), or
   * if the mapper's last frame was drawn for another renderer: one mapper keeps the image of
   * its last frame only; give each renderer a mapper of its own to pick in both. So too for one
   * mapper shared by several volumes of a renderer: Pick sees the image of the volume rendered
   * last).
   * Consistent with what was drawn, clipping and transparency included (the front-most
   * surface that contributed to the pixel). The subvoxel surface point and its normal (world
   * coordinates; the outward one, as in RenderToImage's Normal array) and the object's name are
   * kept for GetPicked*.
   */
  int Pick(vtkRenderer* ren, double displayX, double displayY);
  int GetPickedLabel() const { return this->PickedLabel; }
  bool GetPickedHit() const { return this->PickedHit; }
  vtkGetVector3Macro(PickedPosition, double);
  vtkGetVector3Macro(PickedNormal, double);
  const char* GetPickedName() const;
  ///@}

  ///@{
  /// Empty-space skipping over macro-cells (default on; off only for tests and measurements).
  vtkSetMacro(EmptySpaceSkipping, vtkTypeBool);
  vtkGetMacro(EmptySpaceSkipping, vtkTypeBool);
  vtkBooleanMacro(EmptySpaceSkipping, vtkTypeBool);
  /// Use the generic reference kernel instead of the one specialized for the scene.
  vtkSetMacro(UseReferenceKernel, vtkTypeBool);
  vtkGetMacro(UseReferenceKernel, vtkTypeBool);
  vtkBooleanMacro(UseReferenceKernel, vtkTypeBool);
  /// Threads to use (0: vtkSMPTools' default). The image is the same for any number.
  vtkSetClampMacro(NumberOfThreads, int, 0, 256);
  vtkGetMacro(NumberOfThreads, int);
  /// Threads that rendered tiles in the last frame (at most NumberOfThreads when it is set).
  vtkGetMacro(LastNumberOfThreads, int);
  /// Whether the last Render read the window's depth buffer (and its rays ended at the depth
  /// drawn before the volume). It is read only when something may have drawn there: a prop of
  /// the renderer rendered before the volume in this frame (GetNumberOfPropsRendered: opaque
  /// or translucent geometry, 2D actors, other volumes), a window or renderer that does not
  /// erase, a renderer that keeps the depth of the layers before it, or render passes. First
  /// in its renderer, the volume sees the cleared far plane, which limits no ray.
  vtkGetMacro(LastDepthRead, bool);
  ///@}

  ///@{
  /**
   * Shadows (paper fig. 7, 10): a shadow ray from every surface point toward each light through
   * the labelled volume, with the same reclassification; drawn objects in the way block the
   * light by their opacity. Off by default (one ray per light per pixel).
   */
  vtkSetMacro(Shadows, vtkTypeBool);
  vtkGetMacro(Shadows, vtkTypeBool);
  vtkBooleanMacro(Shadows, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Surface colour from an RGB(A) unsigned char point array of the input (paper §2.5.1, fig. 6,
   * 13): when set, each surface point takes its colour from this array, interpolated
   * ColorDepth voxels underneath the surface along the normal (0: at the boundary, which mixes
   * in the neighbour's colour; the paper used 1-2; clamped to [0, 16], NaN refused with an
   * error). nullptr (default): the object table's colours.
   */
  vtkSetStringMacro(ColorArrayName);
  vtkGetStringMacro(ColorArrayName);
  virtual void SetColorDepth(double);
  virtual double GetColorDepthMinValue() { return 0.0; }
  virtual double GetColorDepthMaxValue() { return 16.0; }
  vtkGetMacro(ColorDepth, double);
  ///@}

  ///@{
  /**
   * Measure the time of each stage of the ray casting (paper §3.3) on one ray in 16; read it
   * with GetLastStageFraction. Off by default.
   */
  vtkSetMacro(StageTiming, vtkTypeBool);
  vtkGetMacro(StageTiming, vtkTypeBool);
  vtkBooleanMacro(StageTiming, vtkTypeBool);
  enum Stages
  {
    STAGE_TRAVERSAL = 0,
    STAGE_ATTRIBUTES,
    STAGE_INTERPOLATION,
    STAGE_GRADIENT,
    STAGE_SURFACE,
    STAGE_SHADING,
    STAGE_SHADOWS,
    NUMBER_OF_STAGES
  };
  /// Share of the last frame's ray-casting time spent in a stage (0..1), -1 if not measured.
  double GetLastStageFraction(int stage) const;
  /// The same as seconds of the last frame (fraction x LastRenderTime), -1 if not measured.
  double GetLastStageTime(int stage) const;
  static const char* GetStageName(int stage);
  ///@}

  /**
   * Renders the volume as seen by the renderer's active camera and lights into `output`, an
   * image of width x height pixels, without OpenGL. Pixel (i, j) is the ray through that pixel's
   * centre at aspect width/height. Point arrays: "Color" (RGBA unsigned char), "Position" (world
   * xyz of the visible surface, double), "Normal" (world unit normal, float: the surface's
   * outward normal, which faces the viewer up to about 15 degrees beyond the silhouette at a
   * grazing ray; the classical render modes' normals face the viewer; surfaces are lit from both
   * sides), "Label" (label of the hit object, int, 0 = none)
   * and "Depth" (window depth in [0, 1], float, 1 = none).
   * Returns 1 on success; 0 on error (reported with vtkErrorMacro; output then empty) or when
   * the frame was aborted (SetAbortExecute from a ProgressEvent observer; output empty, no
   * error). An abort asked for at the last ProgressEvent (1.0, every ray cast) keeps the frame.
   */
  int RenderToImage(vtkRenderer* ren, vtkVolume* vol, int width, int height, vtkImageData* output);

  /**
   * Benchmark aid, the *oracle* of empty-space skipping: an image RenderToImage made earlier
   * of the same view and size. RenderToImage then starts every ray a sample before it enters
   * the macro-cell of the surface that image shows at its pixel, and casts no ray where it shows
   * none. The time of such a frame bounds what better skipping could still win; its image is
   * the same as without the oracle for the same view (and meaningless for another). Null (the
   * default) turns it off; Render ignores it.
   */
  void SetOracleImage(vtkImageData* image);
  vtkGetObjectMacro(OracleImage, vtkImageData);

  ///@{
  /// Statistics of the last frame (all zero, and an empty kernel name, after a frame that failed
  /// before its rays were cast).
  vtkTypeUInt64 GetLastNumberOfRays() const;
  vtkTypeUInt64 GetLastNumberOfSamples() const;
  vtkTypeUInt64 GetLastNumberOfInterpolations() const;
  vtkTypeUInt64 GetLastNumberOfReclassifications() const;
  vtkTypeUInt64 GetLastNumberOfAmbiguousSamples() const;
  vtkTypeUInt64 GetLastNumberOfAttributeInterpolations() const;
  vtkTypeUInt64 GetLastNumberOfRefinementSteps() const;
  vtkTypeUInt64 GetLastNumberOfHits() const;
  vtkTypeUInt64 GetLastNumberOfSkippedCells() const;
  /// Samples in interpolation cells where no object can classify (class 0 without interpolation).
  vtkTypeUInt64 GetLastNumberOfEmptySamples() const;
  vtkTypeUInt64 GetLastNumberOfUnbracketedRoots() const;
  vtkTypeUInt64 GetLastNumberOfZeroGradients() const;
  vtkTypeUInt64 GetLastNumberOfShadowRays() const;
  vtkTypeUInt64 GetLastNumberOfShadowSamples() const;
  vtkTypeUInt64 GetLastNumberOfColorFetches() const;
  vtkTypeUInt64 GetLastNumberOfClippedRays() const;
  /// Rays not cast because no active macro-cell projects onto their pixel (empty-space
  /// skipping in image space); they count among GetLastNumberOfRays.
  vtkTypeUInt64 GetLastNumberOfCulledRays() const;
  /// Wall time of the last frame's ray casting, seconds.
  vtkGetMacro(LastRenderTime, double);
  /// The kernel the last frame ran (e.g. "Reclassify<Trilinear>").
  const char* GetLastKernelName() const;
  /// Bytes the mapper holds beyond its inputs: acceleration structures (macro-cells with their
  /// distances, label signatures, ranges and cell bits; the label lookup), converted copies of
  /// input arrays (none for the types it reads in place), the buffers of the last Render.
  vtkTypeUInt64 GetExtraMemorySize() const;
  /// The part of GetExtraMemorySize that is the last Render's image: colour, depth, position,
  /// normal and label of every pixel (48 bytes; kept for Pick), and the window depth read.
  vtkTypeUInt64 GetFrameMemorySize() const;
  /// Rebuilds of the data-dependent (macro-cells) and table-dependent (lookup) structures.
  int GetNumberOfDataBuilds() const;
  int GetNumberOfTableBuilds() const;
  ///@}

  /// Implementation detail (the ray caster and its caches), shared with the .cxx helpers.
  struct Internals;

  void Render(vtkRenderer* ren, vtkVolume* vol) override;
  void ReleaseGraphicsResources(vtkWindow* win) override;
  vtkMTimeType GetMTime() override;

protected:
  vtkAttributedVolumeMapper();
  ~vtkAttributedVolumeMapper() override;
  int FillInputPortInformation(int port, vtkInformation* info) override;

  vtkAttributedObjectTable* ObjectTable = nullptr;
  char* LabelArrayName = nullptr;
  char* GrayArrayName = nullptr;
  std::string ClassificationArrayNames[4];
  int RenderMode = RECLASSIFY;
  int Interpolation = TRILINEAR;
  int SurfaceLocator = LOCATE_BISECTION;
  int AttributeInterpolation = ATTRIBUTE_TRILINEAR;
  double AttributeThreshold = 0.5;
  double SurfaceTolerance = 1e-3;
  int MaximumRefinementSteps = 30;
  int GradientMethod = GRADIENT_BSPLINE;
  double SampleDistance = 1.0;
  vtkTypeBool AutoAdjustSampleDistances = 1;
  double LastSampleDistance = 0;
  double ImageSampleDistance = 1.0;
  vtkTypeBool AutoAdjustImageSampleDistance = 1;
  double MaximumImageSampleDistance = 4.0;
  double LastImageSampleDistance = 1.0;
  int PickedLabel = 0;
  bool PickedHit = false;
  double PickedPosition[3] = { 0, 0, 0 };
  double PickedNormal[3] = { 0, 0, 0 };
  vtkTypeBool EmptySpaceSkipping = 1;
  vtkTypeBool UseReferenceKernel = 0;
  int NumberOfThreads = 0;
  vtkImageData* OracleImage = nullptr;
  int LastNumberOfThreads = 0;
  bool LastDepthRead = false;
  double LastRenderTime = 0;
  vtkTypeBool Shadows = 0;
  char* ColorArrayName = nullptr;
  double ColorDepth = 1.0;
  vtkTypeBool StageTiming = 0;

private:
  void SetClamped(double& member, double value, double lo, double hi, const char* name);
  void SetPositive(double& member, double value, const char* name);
  vtkAttributedVolumeMapper(const vtkAttributedVolumeMapper&) = delete;
  void operator=(const vtkAttributedVolumeMapper&) = delete;

  std::unique_ptr<Internals> Impl;
};

#endif
