/**
 * @class   vtkAttributedVolumeDisplay
 * @brief   Private helper: reads the renderer's depth buffer and composites a CPU-rendered RGBA
 *          image with per-pixel depth into an OpenGL render window.
 *
 * vtkAttributedVolumeMapper casts its rays on the CPU. This class is its only contact with
 * OpenGL:
 *
 * - ReadDepth() reads the z-buffer over the renderer's (tiled) viewport, so that rays can stop
 *   at opaque geometry. Call it from vtkVolumeMapper::Render(), i.e. from the renderer's
 *   volumetric pass, which in VTK 9.1 runs after the opaque (and translucent) polygonal passes.
 * - Draw() uploads the RGBA image (straight alpha) and its window depth as two textures and
 *   draws one quad over the viewport, scissored to the box of the image's surface pixels, whose
 *   fragment shader writes the premultiplied colour (depth test GL_LEQUAL, no depth writes),
 *   then draws it again with colour writes masked to write gl_FragDepth of the (nearly)
 *   opaque pixels (alpha byte >= 254, i.e. alpha >= 0.994; a ray stops at 0.995); an image
 *   without translucent pixels takes one pass that writes both (the same result). So the
 *   result intermixes per pixel with opaque geometry in front of and behind the volume; later
 *   geometry (e.g. a second volume) is hidden where the volume is opaque, from the depth of
 *   the pixel's first surface (which may be a translucent one in front of the opaque one), and
 *   sees through pixels that are translucent, as through VTK's own volumes: a second volume
 *   behind is then composited over the first (draw order; sort the renderer's volumes back to
 *   front with its culler for the right order). Pixels with alpha 0 or depth >= 1 are
 *   discarded and leave the framebuffer untouched.
 *
 * Every piece of GL state changed goes through vtkOpenGLState and is restored before returning;
 * the module makes no GL call of its own (only VTK's), so it needs no direct link to libOpenGL.
 * The two textures, their GL names and the shader quad live as long as the context; each Draw()
 * only re-specifies the texture images (any size: a resized viewport or a reduced-resolution
 * image needs nothing special). Graphics resources follow the window: they are rebuilt after the
 * window's context was re-created (vtkOpenGLRenderWindow::GetContextCreationTime(), e.g. after
 * Finalize()) or when Draw() is called for a different window, and freed by
 * ReleaseGraphicsResources().
 *
 * Pitfalls worth knowing (VTK 9.1):
 * - vtkOpenGLRenderWindow::GetZbufferData always reads the window's render framebuffer
 *   (resolving MSAA by a depth blit), not whatever FBO is bound: right for the standard
 *   vtkOpenGLRenderer path, stale inside render passes that draw into their own FBO
 *   (vtkSSAOPass: the volume found no surface at all). ReadDepth() reads the bound draw
 *   framebuffer's depth itself when it is not the window's (not multisampled), and Draw()'s
 *   G-buffer variant writes zero into vtkSSAOPass's outputs (draw buffers 1 and 2), as VTK's
 *   mappers do without normals.
 * - Translucent polygonal geometry is drawn before volumes and writes no depth, so the volume is
 *   composited over it (as with every VTK volume mapper, unless depth peeling for volumes is on;
 *   the mapper then renders after the peeling, at the renderer's EndEvent, with the same result).
 *
 * Private to the AttributedVolume module (not installed, not wrapped).
 */

#ifndef vtkAttributedVolumeDisplay_h
#define vtkAttributedVolumeDisplay_h

#include "vtkAttributedVolumeModule.h" // For export macro
#include "vtkObject.h"

#include <memory> // For std::unique_ptr
#include <vector> // For std::vector

class vtkRenderer;
class vtkWindow;

class VTKATTRIBUTEDVOLUME_EXPORT vtkAttributedVolumeDisplay : public vtkObject
{
public:
  static vtkAttributedVolumeDisplay* New();
  vtkTypeMacro(vtkAttributedVolumeDisplay, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Reads the depth buffer over the renderer's viewport (call before drawing the volume, after
   * opaque geometry): width*height floats in [0,1], row-major from the bottom row, like
   * vtkRenderWindow::GetZbufferData. width/height are the renderer's tiled viewport size in
   * pixels. Returns false (and leaves depth empty, width = height = 0) if the renderer has no
   * OpenGL window, an empty viewport, or the read fails.
   */
  bool ReadDepth(vtkRenderer* ren, std::vector<float>& depth, int& width, int& height);

  /**
   * Draws an RGBA image (straight, non-premultiplied alpha; width*height*4 bytes, bottom row
   * first) with a per-pixel window depth (width*height floats in [0,1]; 1.0 or alpha == 0 means
   * "no surface": the fragment is discarded) as one quad over the renderer's whole viewport.
   * An image smaller (or larger) than the viewport is scaled to it; colour with nearest or
   * bilinear filtering (see LinearInterpolation), depth and the discard decision always from
   * the nearest image pixel (a NaN depth is discarded too, depths below 0 are clamped). Only
   * the fragments within the bounding box of the pixels with a surface are rasterized (inside
   * the renderer's scissor box); an image without one draws nothing. Call
   * it while the renderer is being rendered (from a mapper's Render()): it draws into the
   * framebuffer currently bound for drawing, after making the window's context current.
   * `gBuffer`: a pass renders into a G-buffer (vtkSSAOPass): zero is written into its draw
   * buffers 1 and 2 (view position and normal) where the volume is opaque.
   */
  void Draw(vtkRenderer* ren, const unsigned char* rgba, const float* depth, int width, int height,
    bool gBuffer = false);

  /**
   * Frees the textures and the shader quad (call from the mapper's ReleaseGraphicsResources).
   */
  void ReleaseGraphicsResources(vtkWindow* win);

  ///@{
  /**
   * How colour is scaled up when the image is smaller than the viewport: bilinear
   * interpolation of premultiplied colour (true, default; no dark fringes at silhouettes;
   * pixels without a surface count as transparent) or nearest pixel (false). Depth is always taken
   * from the nearest pixel. When the image size equals the viewport size the image is copied 1:1
   * either way.
   */
  vtkSetMacro(LinearInterpolation, bool);
  vtkGetMacro(LinearInterpolation, bool);
  vtkBooleanMacro(LinearInterpolation, bool);
  ///@}

  /**
   * The object errors are reported on: the mapper that owns the display, so that its
   * ErrorEvent observers see them (the display is private to it). Null (the default): the
   * display itself. Not reference-counted: the owner holds the display, not the reverse.
   */
  void SetReporter(vtkObject* owner) { this->Reporter = owner; }

protected:
  vtkAttributedVolumeDisplay();
  ~vtkAttributedVolumeDisplay() override;

  bool LinearInterpolation = true;
  vtkObject* Reporter = nullptr;

private:
  vtkAttributedVolumeDisplay(const vtkAttributedVolumeDisplay&) = delete;
  void operator=(const vtkAttributedVolumeDisplay&) = delete;

  class vtkInternals;
  std::unique_ptr<vtkInternals> Internals;
};

#endif
