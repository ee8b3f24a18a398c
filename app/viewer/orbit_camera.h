// Orbit camera controller: pure functions from a CameraSpec and a mouse or
// script motion to the new CameraSpec. The target is the orbit centre.
#pragma once

#include "scene/camera.h"

namespace pv {

// Turns the eye around the target: yaw about the camera's up vector, pitch
// about its right vector, both in degrees. Pitch stops short of the poles.
CameraSpec orbit(const CameraSpec& c, float yaw_deg, float pitch_deg);

// Moves the eye along the view ray: the eye-target distance is multiplied by
// factor (> 0; < 1 moves closer). The distance never drops below min_distance.
CameraSpec dolly(const CameraSpec& c, float factor, float min_distance = 1e-4f);

// Moves eye and target together in the image plane; dx, dy are fractions of
// the viewport height (so a drag moves the scene point under the cursor).
CameraSpec pan(const CameraSpec& c, float dx, float dy);

// Keeps the view direction and fov, aims at the bounds' centre and backs off
// until the bounding sphere fits in the narrower field of view.
CameraSpec frame_scene(const CameraSpec& c, const Bounds3& bounds, float aspect);

// Mouse mapping used by the window (pixels -> camera motion).
inline constexpr float kOrbitDegPerPixel = 0.3f;
inline constexpr float kDollyPerPixel = 0.005f;   // exp(dy * this)
inline constexpr float kDollyPerWheelStep = 0.9f; // distance factor per wheel notch

}  // namespace pv
