"""AttributedVolume: subvoxel attribute-reclassification ray casting of labelled volumes.

    from attributedvolume import vtkAttributedVolumeMapper, vtkAttributedObjectTable
"""
import vtkmodules.vtkRenderingCore  # noqa: F401  (base classes must be loaded first)
import vtkmodules.vtkRenderingVolume  # noqa: F401
from .vtkAttributedVolume import *  # noqa: F401,F403
