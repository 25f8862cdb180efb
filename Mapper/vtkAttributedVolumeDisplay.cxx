#include "vtkAttributedVolumeDisplay.h"

#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLFramebufferObject.h"
#include "vtkOpenGLQuadHelper.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLShaderCache.h"
#include "vtkOpenGLState.h"
#include "vtkPixelBufferObject.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkShaderProgram.h"
#include "vtkSmartPointer.h"
#include "vtkTextureObject.h"
#include "vtk_glew.h" // GL enums only: every GL call goes through VTK classes

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

namespace
{
// The smallest alpha byte of an opaque pixel: a ray stops at alpha 0.995, which rounds to 254.
// Only opaque pixels write depth (the shader's depthOnly pass).
constexpr unsigned char OpaqueAlpha = 254;

// The vertex shader is vtkOpenGLQuadHelper's default: a [-1,1]^2 quad (the whole current
// viewport) with texCoord in [0,1]^2. At a pixel centre texCoord * texSize is (i + 0.5) * w / W,
// so a 1:1 image maps to exact texels and a 1:k image to the nearest one. Texels are read with
// texelFetch (no GL filtering), so depth is never interpolated and colour is interpolated in the
// shader on premultiplied values.
const char* const avolDisplayFS = R"GLSL(//VTK::System::Dec
//VTK::Output::Dec
uniform sampler2D colorTex;  // RGBA8, straight alpha, nearest, clamp
uniform sampler2D depthTex;  // R32F window depth, nearest, clamp
uniform ivec2 texSize;        // image size in pixels
uniform int linearColor;      // 1: bilinear premultiplied colour, 0: nearest
uniform int depthOnly;        // 1: opaque pixels only (the depth pass, or the one pass of an opaque image)
in vec2 texCoord;

// A texel as premultiplied colour; one without a surface (depth 1) is transparent.
vec4 premultipliedTexel(ivec2 p)
{
  ivec2 q = clamp(p, ivec2(0), texSize - ivec2(1));
  vec4 c = texelFetch(colorTex, q, 0);
  float a = texelFetch(depthTex, q, 0).r < 1.0 ? c.a : 0.0;
  return vec4(c.rgb * a, a);
}

void main()
{
  vec2 pos = texCoord * vec2(texSize); // in image pixels
  ivec2 nearest = clamp(ivec2(floor(pos)), ivec2(0), texSize - ivec2(1));
  float depth = texelFetch(depthTex, nearest, 0).r;
  vec4 color = texelFetch(colorTex, nearest, 0);
  if (color.a <= 0.0 || depth >= 1.0 || isnan(depth))
  {
    discard;
  }
  // Only (nearly) opaque pixels, alpha byte 254 or 255 (a ray stops at 0.995), occlude what is
  // drawn after them; a later volume sees through translucent ones, as through VTK's volumes.
  if (depthOnly != 0 && color.a * 255.0 < 253.5) // (OpaqueAlpha)
  {
    discard;
  }
  gl_FragDepth = clamp(depth, 0.0, 1.0);
  if (linearColor != 0)
  {
    vec2 p = pos - vec2(0.5);
    vec2 base = floor(p);
    vec2 f = p - base;
    ivec2 i0 = ivec2(base);
    vec4 c00 = premultipliedTexel(i0);
    vec4 c10 = premultipliedTexel(i0 + ivec2(1, 0));
    vec4 c01 = premultipliedTexel(i0 + ivec2(0, 1));
    vec4 c11 = premultipliedTexel(i0 + ivec2(1, 1));
    gl_FragData[0] = mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y);
  }
  else
  {
    gl_FragData[0] = vec4(color.rgb * color.a, color.a);
  }
  //AVOL::GBuffer
}
)GLSL";

// The G-buffer variant (Draw's gBuffer: vtkSSAOPass, view position and normal in draw buffers 1
// and 2) writes what VTK's own mappers write without normals: zero, the volume neither shades
// nor occludes in it. Blended as the colour is, an opaque pixel replaces what is there and a
// translucent one (alpha 0 here) leaves the geometry behind it. Only that variant declares the
// outputs: the draw buffers of other passes (depth peeling's) are not touched.
const char* const avolGBufferFS = R"GLSL(
  vec4 none = vec4(0.0, 0.0, 0.0, color.a * 255.0 < 253.5 ? 0.0 : 1.0);
  gl_FragData[1] = none;
  gl_FragData[2] = none;
)GLSL";
}

//------------------------------------------------------------------------------
class vtkAttributedVolumeDisplay::vtkInternals
{
public:
  // The window the resources below belong to. Only compared, never dereferenced: the
  // resources register themselves with the window, which frees them when it goes away.
  vtkOpenGLRenderWindow* Window = nullptr;
  // The window's context creation time when the resources were made; a newer context means
  // the old GL objects are gone.
  vtkMTimeType ContextTime = 0;
  vtkSmartPointer<vtkTextureObject> Color;
  vtkSmartPointer<vtkTextureObject> Depth;
  std::unique_ptr<vtkOpenGLQuadHelper> Quad[2]; // [1]: the G-buffer variant

  void Release()
  {
    // Each of these pushes the context of the window it is registered with (if any).
    this->Quad[0].reset();
    this->Quad[1].reset();
    if (this->Color)
    {
      this->Color->ReleaseGraphicsResources(this->Window);
    }
    if (this->Depth)
    {
      this->Depth->ReleaseGraphicsResources(this->Window);
    }
    this->Color = nullptr;
    this->Depth = nullptr;
    this->Window = nullptr;
    this->ContextTime = 0;
  }

  void Prepare(vtkOpenGLRenderWindow* win)
  {
    if (this->Window != win || win->GetContextCreationTime() > this->ContextTime)
    {
      this->Release();
    }
    this->Window = win;
    this->ContextTime = win->GetContextCreationTime();
    for (vtkSmartPointer<vtkTextureObject>* tex : { &this->Color, &this->Depth })
    {
      if (!*tex)
      {
        *tex = vtkSmartPointer<vtkTextureObject>::New();
        (*tex)->SetMinificationFilter(vtkTextureObject::Nearest);
        (*tex)->SetMagnificationFilter(vtkTextureObject::Nearest);
        (*tex)->SetWrapS(vtkTextureObject::ClampToEdge);
        (*tex)->SetWrapT(vtkTextureObject::ClampToEdge);
      }
      (*tex)->SetContext(win);
    }
  }

  // Uploads an image into the texture. The texture object (and its GL name and parameters)
  // lives as long as the context; each upload re-specifies the level-0 image with
  // Create2DFromRaw. A glTexSubImage2D path for an unchanged size was measured to make no
  // difference on Mesa llvmpipe (0.4 ms for 1024x768 RGBA + R32F), and it would need the module
  // to link libOpenGL directly (VTK::glew does not provide GL 1.1 entry points), so every GL
  // call here goes through VTK.
  static bool Upload(vtkTextureObject* tex,
    int w,
    int h,
    int comps,
    int vtktype,
    unsigned int internalFormat,
    unsigned int format,
    const void* data)
  {
    // SetContext() resets the formats, so state them every time.
    tex->SetInternalFormat(internalFormat);
    tex->SetFormat(format);
    return tex->Create2DFromRaw(w, h, comps, vtktype, const_cast<void*>(data));
  }
};

//------------------------------------------------------------------------------
vtkStandardNewMacro(vtkAttributedVolumeDisplay);

// An error of the display, raised on its Reporter (the owning mapper) when it has one.
#define avolDisplayError(x)                                                                       \
  vtkErrorWithObjectMacro(this->Reporter ? this->Reporter : static_cast<vtkObject*>(this), x)

//------------------------------------------------------------------------------
vtkAttributedVolumeDisplay::vtkAttributedVolumeDisplay()
  : Internals(new vtkInternals)
{
}

//------------------------------------------------------------------------------
vtkAttributedVolumeDisplay::~vtkAttributedVolumeDisplay()
{
  this->Internals->Release();
}

//------------------------------------------------------------------------------
namespace
{
/// The depth of framebuffer `fbo` over the current viewport (w x h pixels) into z: false if the
/// viewport is another size or the framebuffer is multisampled (its depth cannot be read).
bool ReadBoundDepth(vtkOpenGLRenderWindow* win, unsigned int fbo, int w, int h, float* z)
{
  vtkOpenGLState* ostate = win->GetState();
  int viewport[4] = { 0, 0, 0, 0 };
  ostate->vtkglGetIntegerv(GL_VIEWPORT, viewport);
  int samples = 0;
  ostate->vtkglGetIntegerv(GL_SAMPLE_BUFFERS, &samples); // (of the draw framebuffer: fbo)
  if (viewport[2] != w || viewport[3] != h || samples != 0)
  {
    return false;
  }
  int packAlignment = 4;
  ostate->vtkglGetIntegerv(GL_PACK_ALIGNMENT, &packAlignment);
  ostate->PushReadFramebufferBinding();
  ostate->vtkglBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  vtkNew<vtkPixelBufferObject> pbo;
  pbo->SetContext(win);
  int extent[4] = { viewport[0], viewport[0] + w - 1, viewport[1], viewport[1] + h - 1 };
  vtkOpenGLFramebufferObject::Download(extent, VTK_FLOAT, 1, GL_FLOAT, GL_DEPTH_COMPONENT, pbo);
  unsigned int dims[2] = { static_cast<unsigned int>(w), static_cast<unsigned int>(h) };
  vtkIdType increments[2] = { 0, 0 };
  const bool ok = pbo->Download2D(VTK_FLOAT, z, dims, 1, increments);
  ostate->PopReadFramebufferBinding();
  ostate->vtkglPixelStorei(GL_PACK_ALIGNMENT, packAlignment);
  return ok;
}
}

//------------------------------------------------------------------------------
bool vtkAttributedVolumeDisplay::ReadDepth(vtkRenderer* ren,
  std::vector<float>& depth,
  int& width,
  int& height)
{
  depth.clear();
  width = height = 0;
  vtkOpenGLRenderWindow* win =
    ren ? vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow()) : nullptr;
  if (!win)
  {
    return false;
  }
  int w = 0, h = 0, x0 = 0, y0 = 0;
  ren->GetTiledSizeAndOrigin(&w, &h, &x0, &y0);
  if (w <= 0 || h <= 0)
  {
    return false;
  }

  std::vector<float> z(static_cast<size_t>(w) * static_cast<size_t>(h));
  int ok = VTK_ERROR;
  win->MakeCurrent();
  unsigned int drawBinding = 0, drawBuffer = 0;
  win->GetState()->GetCurrentDrawFramebufferState(drawBinding, drawBuffer);
  vtkOpenGLFramebufferObject* own = win->GetRenderFramebuffer();
  if (own && drawBinding != 0 && drawBinding != own->GetFBOIndex())
  {
    // A render pass draws into a framebuffer of its own (vtkSSAOPass's G-buffer, ...): the
    // geometry the rays must stop at is in that one's depth (the window's is stale).
    if (!ReadBoundDepth(win, drawBinding, w, h, z.data()))
    {
      avolDisplayError("Reading the depth of the render pass's framebuffer failed (a multisampled "
                    "one cannot be read; the viewport must be the renderer's size).");
      return false;
    }
    ok = VTK_OK;
  }
  else
  {
    // GetZbufferData reads the window's render framebuffer (resolving MSAA through a depth
    // blit) but leaves the scissor test disabled and the pack alignment at 1: restore both.
    vtkOpenGLState* ostate = win->GetState();
    vtkOpenGLState::ScopedglEnableDisable scissorSaver(ostate, GL_SCISSOR_TEST);
    int packAlignment = 4;
    ostate->vtkglGetIntegerv(GL_PACK_ALIGNMENT, &packAlignment);
    ok = win->GetZbufferData(x0, y0, x0 + w - 1, y0 + h - 1, z.data());
    ostate->vtkglPixelStorei(GL_PACK_ALIGNMENT, packAlignment);
  }
  if (ok != VTK_OK)
  {
    avolDisplayError("Reading the depth buffer failed.");
    return false;
  }
  depth.swap(z);
  width = w;
  height = h;
  return true;
}

//------------------------------------------------------------------------------
void vtkAttributedVolumeDisplay::Draw(vtkRenderer* ren,
  const unsigned char* rgba,
  const float* depth,
  int width,
  int height,
  bool gBuffer)
{
  if (!ren || !rgba || !depth || width <= 0 || height <= 0)
  {
    return;
  }
  vtkRenderWindow* rw = ren->GetRenderWindow();
  vtkOpenGLRenderWindow* win = vtkOpenGLRenderWindow::SafeDownCast(rw);
  if (!win)
  {
    if (rw)
    {
      avolDisplayError("Draw needs an OpenGL render window, not a " << rw->GetClassName() << ".");
    }
    return;
  }
  int vpw = 0, vph = 0, vpx = 0, vpy = 0;
  ren->GetTiledSizeAndOrigin(&vpw, &vph, &vpx, &vpy);
  if (vpw <= 0 || vph <= 0)
  {
    return;
  }
  int maxSize = 0;
  win->GetState()->vtkglGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  if (maxSize > 0 && (width > maxSize || height > maxSize))
  {
    avolDisplayError(
      "Image " << width << "x" << height << " exceeds the maximum texture size " << maxSize << ".");
    return;
  }

  // Only fragments whose nearest image pixel has a surface can draw; the others would be
  // discarded after shading. A scissor box around those pixels spares the rasterizer the rest
  // (Mesa llvmpipe shades a 512^2 quad in about 5.5 ms): the box, in viewport pixels, of the
  // fragments whose nearest pixel lies in the image's bounding box of surface pixels, a pixel
  // wider for rounding. An image without a surface draws nothing.
  // The same scan tells whether any surface pixel is translucent: without one, a single pass
  // writes colour and depth together (the two passes below give the same result).
  int box[4];
  bool translucent = false;
  {
    int lo[2] = { width, height }, hi[2] = { -1, -1 };
    for (int j = 0; j < height; ++j)
    {
      const std::size_t row = static_cast<std::size_t>(j) * static_cast<std::size_t>(width);
      for (int i = 0; i < width; ++i)
      {
        const unsigned char alpha = rgba[4 * (row + i) + 3];
        if (depth[row + i] < 1.f && alpha > 0)
        {
          translucent |= alpha < OpaqueAlpha;
          lo[0] = std::min(lo[0], i);
          hi[0] = std::max(hi[0], i);
          lo[1] = std::min(lo[1], j);
          hi[1] = j;
        }
      }
    }
    if (hi[0] < 0)
    {
      return;
    }
    const int size[2] = { width, height }, viewport[2] = { vpw, vph };
    for (int a = 0; a < 2; ++a)
    {
      // Fragment x (centre x + 0.5) reads pixel floor((x + 0.5) * size / viewport).
      const double scale = double(viewport[a]) / size[a];
      const int first = int(std::ceil(lo[a] * scale - 0.5)) - 1;
      const int end = int(std::ceil((hi[a] + 1) * scale - 0.5)) + 1;
      box[a] = std::max(first, 0);
      box[a + 2] = std::min(end, viewport[a]) - box[a];
    }
    box[0] += vpx;
    box[1] += vpy;
  }

  win->MakeCurrent();
  vtkInternals& in = *this->Internals;
  in.Prepare(win);
  vtkOpenGLState* ostate = win->GetState();
  if (ostate->GetEnumState(GL_SCISSOR_TEST))
  {
    // Within the renderer's own scissor box (its viewport, or a narrower vtkCamera rect).
    int current[4];
    ostate->vtkglGetIntegerv(GL_SCISSOR_BOX, current);
    const int x0 = std::max(box[0], current[0]), y0 = std::max(box[1], current[1]);
    const int x1 = std::min(box[0] + box[2], current[0] + current[2]);
    const int y1 = std::min(box[1] + box[3], current[1] + current[3]);
    if (x1 <= x0 || y1 <= y0)
    {
      return;
    }
    box[0] = x0;
    box[1] = y0;
    box[2] = x1 - x0;
    box[3] = y1 - y0;
  }

  // Textures.
  {
    // Rows are tightly packed; restore the caller's unpack state afterwards.
    int unpackAlignment = 4, unpackRowLength = 0;
    ostate->vtkglGetIntegerv(GL_UNPACK_ALIGNMENT, &unpackAlignment);
    ostate->vtkglGetIntegerv(GL_UNPACK_ROW_LENGTH, &unpackRowLength);
    ostate->vtkglPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    ostate->vtkglPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    vtkOpenGLState::ScopedglActiveTexture activeTextureSaver(ostate);
    bool ok =
      vtkInternals::Upload(in.Color, width, height, 4, VTK_UNSIGNED_CHAR, GL_RGBA8, GL_RGBA, rgba);
    ok = ok && vtkInternals::Upload(in.Depth, width, height, 1, VTK_FLOAT, GL_R32F, GL_RED, depth);
    ostate->vtkglPixelStorei(GL_UNPACK_ALIGNMENT, unpackAlignment);
    ostate->vtkglPixelStorei(GL_UNPACK_ROW_LENGTH, unpackRowLength);
    if (!ok)
    {
      avolDisplayError("Uploading the " << width << "x" << height << " image failed.");
      return;
    }
  }

  // Shader quad.
  std::unique_ptr<vtkOpenGLQuadHelper>& quad = in.Quad[gBuffer ? 1 : 0];
  if (!quad)
  {
    std::string fs = avolDisplayFS;
    vtkShaderProgram::Substitute(fs, "//AVOL::GBuffer", gBuffer ? avolGBufferFS : "");
    quad.reset(new vtkOpenGLQuadHelper(win, nullptr, fs.c_str(), nullptr));
  }
  else
  {
    win->GetShaderCache()->ReadyShaderProgram(quad->Program);
  }
  if (!quad->Program || !quad->Program->GetCompiled())
  {
    avolDisplayError("The display shader failed to compile.");
    quad.reset();
    return;
  }

  // State: everything changed here is restored when the savers go out of scope.
  vtkOpenGLState::ScopedglViewport viewportSaver(ostate);
  vtkOpenGLState::ScopedglScissor scissorSaver(ostate);
  vtkOpenGLState::ScopedglEnableDisable scissorTestSaver(ostate, GL_SCISSOR_TEST);
  vtkOpenGLState::ScopedglEnableDisable depthTestSaver(ostate, GL_DEPTH_TEST);
  vtkOpenGLState::ScopedglEnableDisable blendSaver(ostate, GL_BLEND);
  vtkOpenGLState::ScopedglEnableDisable cullSaver(ostate, GL_CULL_FACE);
  vtkOpenGLState::ScopedglDepthFunc depthFuncSaver(ostate);
  vtkOpenGLState::ScopedglDepthMask depthMaskSaver(ostate);
  vtkOpenGLState::ScopedglColorMask colorMaskSaver(ostate);
  vtkOpenGLState::ScopedglBlendFuncSeparate blendFuncSaver(ostate);
  vtkOpenGLState::ScopedglActiveTexture activeTextureSaver(ostate);

  ostate->vtkglViewport(vpx, vpy, vpw, vph);
  ostate->vtkglEnable(GL_SCISSOR_TEST);
  ostate->vtkglScissor(box[0], box[1], box[2], box[3]);
  ostate->vtkglEnable(GL_DEPTH_TEST);
  ostate->vtkglDepthFunc(GL_LEQUAL);
  ostate->vtkglDepthMask(GL_FALSE);
  ostate->vtkglDisable(GL_CULL_FACE);
  ostate->vtkglEnable(GL_BLEND);
  ostate->vtkglBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  in.Color->Activate();
  in.Depth->Activate();
  vtkShaderProgram* prog = quad->Program;
  prog->SetUniformi("colorTex", in.Color->GetTextureUnit());
  prog->SetUniformi("depthTex", in.Depth->GetTextureUnit());
  const int texSize[2] = { width, height };
  prog->SetUniform2i("texSize", texSize);
  const bool resampled = width != vpw || height != vph;
  prog->SetUniformi("linearColor", (this->LinearInterpolation && resampled) ? 1 : 0);

  // With translucent pixels, two passes: the colour of every pixel (tested against the
  // window's depth, writing none), then the depth of the opaque ones. Else one pass writes both.
  if (translucent)
  {
    prog->SetUniformi("depthOnly", 0);
    quad->Render();
    ostate->vtkglColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  }
  ostate->vtkglDepthMask(GL_TRUE);
  prog->SetUniformi("depthOnly", 1);
  quad->Render();

  in.Depth->Deactivate();
  in.Color->Deactivate();
}

//------------------------------------------------------------------------------
void vtkAttributedVolumeDisplay::ReleaseGraphicsResources(vtkWindow*)
{
  this->Internals->Release();
}

//------------------------------------------------------------------------------
void vtkAttributedVolumeDisplay::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LinearInterpolation: " << (this->LinearInterpolation ? "On" : "Off") << "\n";
  os << indent << "Reporter: " << static_cast<const void*>(this->Reporter) << "\n";
  const vtkInternals& in = *this->Internals;
  os << indent << "Texture size: " << (in.Color ? static_cast<int>(in.Color->GetWidth()) : 0) << "x"
     << (in.Color ? static_cast<int>(in.Color->GetHeight()) : 0) << "\n";
}
