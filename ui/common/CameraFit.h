#pragma once
/// \file CameraFit.h
/// Fitting a VTK camera to a bounding box tightly (the views' "reset camera").

class vtkRenderer;

namespace qs::ui {

/// Points `renderer`'s active camera at the centre of `bounds` (xmin, xmax, ymin, ymax, zmin,
/// zmax) along its current direction of projection and moves it (perspective: its distance;
/// parallel: its scale) so that the box's eight corners fill `fill` (0 < fill <= 1) of the
/// viewport's half-width or half-height, whichever binds first, and all lie inside it. VTK's
/// ResetCamera fits the box's bounding sphere instead, which leaves a flat part (a scanned
/// plate, a sphere cap) small in the middle of the view. The viewport's aspect is the renderer's
/// current one (its window's size). Resets the clipping range. Does nothing for an empty box.
void fitCameraToBounds(vtkRenderer* renderer, const double bounds[6], double fill = 0.9);

}  // namespace qs::ui
