#include "pad_contacts.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <mutex>

namespace kumitate {

namespace {

// MuJoCo's own box-box function, kept for every pair the pad model does not take.
mjfCollision mujoco_box_box = nullptr;

bool is_pad(const mjModel* m, int g) {
  const int address = m->name_geomadr[g];
  if (address < 0) return false;
  const char* const name = m->names + address;
  const std::size_t length = std::strlen(name);
  const std::size_t suffix = std::strlen(kPadSuffix);
  return length >= suffix && std::strcmp(name + length - suffix, kPadSuffix) == 0;
}

struct Box {
  mjtNum center[3];
  mjtNum axis[3][3];  // the box's axes, world frame
  mjtNum half[3];
};

Box box_of(const mjModel* m, const mjData* d, int g) {
  Box b;
  const mjtNum* const x = d->geom_xpos + 3 * g;
  const mjtNum* const r = d->geom_xmat + 9 * g;  // row-major: column j is axis j
  for (int i = 0; i < 3; ++i) {
    b.center[i] = x[i];
    b.half[i] = m->geom_size[3 * g + i];
    for (int j = 0; j < 3; ++j) b.axis[j][i] = r[3 * i + j];
  }
  return b;
}

mjtNum dot(const mjtNum* a, const mjtNum* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// A point of the contact polygon in the pad's face frame: along its two
// in-plane axes and its height above the face (negative: inside the pad).
struct FacePoint {
  mjtNum x, y, h;
};

// Sutherland-Hodgman: the part of `in` (n points) where sign * coordinate
// `xy` (0: x, 1: y) <= limit; returns the point count written to `out`.
int clip(const FacePoint* in, int n, FacePoint* out, int xy, mjtNum sign, mjtNum limit) {
  auto value = [&](const FacePoint& p) { return sign * (xy == 0 ? p.x : p.y) - limit; };
  int count = 0;
  for (int a = 0; a < n; ++a) {
    const FacePoint& p = in[a];
    const FacePoint& q = in[(a + 1) % n];
    const mjtNum vp = value(p);
    const mjtNum vq = value(q);
    if (vp <= 0) out[count++] = p;
    if ((vp < 0 && vq > 0) || (vp > 0 && vq < 0)) {
      const mjtNum t = vp / (vp - vq);
      out[count++] = {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.h + t * (q.h - p.h)};
    }
  }
  return count;
}

// An inner box of a part pressed by a finger pad (a box). When the part's box reaches into
// the pad less than half the pad's thickness, the pad touches it with its
// face: every face of the part's box that faces the pad, clipped to the pad's
// face rectangle, gives a contact at each corner of the clipped polygon that
// lies within `margin` of the face, with the pad's face normal and the
// corner's height as distance. Deeper pairs (a part's box beside the pad, or
// through it), exact boxes and pairs without a pad go to MuJoCo's own function.
int pad_box(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const bool pad1 = is_pad(m, g1);
  if (pad1 == is_pad(m, g2) || m->geom_group[pad1 ? g2 : g1] != kInnerBoxGroup) return mujoco_box_box(m, d, con, g1, g2, margin);
  const Box pad = box_of(m, d, pad1 ? g1 : g2);
  const Box part = box_of(m, d, pad1 ? g2 : g1);
  // The pad's face: across its thinnest axis, on the part's side.
  int k = 0;
  for (int a = 1; a < 3; ++a)
    if (pad.half[a] < pad.half[k]) k = a;
  mjtNum offset[3];
  for (int i = 0; i < 3; ++i) offset[i] = part.center[i] - pad.center[i];
  const mjtNum side = dot(offset, pad.axis[k]) >= 0 ? 1.0 : -1.0;
  mjtNum normal[3], face[3];
  for (int i = 0; i < 3; ++i) {
    normal[i] = side * pad.axis[k][i];
    face[i] = pad.center[i] + normal[i] * pad.half[k];
  }
  // The part box's lowest point above the face.
  mjtNum rel[3];
  for (int i = 0; i < 3; ++i) rel[i] = part.center[i] - face[i];
  mjtNum lowest = dot(rel, normal);
  for (int a = 0; a < 3; ++a) lowest -= part.half[a] * std::fabs(dot(part.axis[a], normal));
  if (lowest < -pad.half[k]) return mujoco_box_box(m, d, con, g1, g2, margin);
  if (lowest >= margin) return 0;  // wholly beyond the face plane: the pad lies below it
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  const mjtNum contact_normal = pad1 ? 1.0 : -1.0;  // MuJoCo's normal points from geom1 to geom2
  int count = 0;
  for (int a = 0; a < 3; ++a) {
    for (const mjtNum sign : {-1.0, 1.0}) {
      // Faces whose outward normal points towards the pad.
      if (sign * dot(part.axis[a], normal) > -1e-9) continue;
      const int b = (a + 1) % 3;
      const int c = (a + 2) % 3;
      FacePoint polygon[8];
      const mjtNum corner_signs[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
      for (int q = 0; q < 4; ++q) {
        mjtNum p[3];
        for (int e = 0; e < 3; ++e)
          p[e] = rel[e] + sign * part.half[a] * part.axis[a][e] + corner_signs[q][0] * part.half[b] * part.axis[b][e] +
                 corner_signs[q][1] * part.half[c] * part.axis[c][e];
        polygon[q] = {dot(p, pad.axis[i]), dot(p, pad.axis[j]), dot(p, normal)};
      }
      FacePoint scratch[8];
      int n = 4;
      n = clip(polygon, n, scratch, 0, 1.0, pad.half[i]);
      n = clip(scratch, n, polygon, 0, -1.0, pad.half[i]);
      n = clip(polygon, n, scratch, 1, 1.0, pad.half[j]);
      n = clip(scratch, n, polygon, 1, -1.0, pad.half[j]);
      for (int q = 0; q < n && count < mjMAXCONPAIR; ++q) {
        const FacePoint& p = polygon[q];
        if (p.h >= margin) continue;
        mjContact& out = con[count++];
        out.dist = p.h;
        for (int e = 0; e < 3; ++e) {
          out.pos[e] = face[e] + p.x * pad.axis[i][e] + p.y * pad.axis[j][e] + 0.5 * p.h * normal[e];
          out.frame[e] = contact_normal * normal[e];
        }
        for (int e = 3; e < 9; ++e) out.frame[e] = 0;
      }
    }
  }
  return count;
}

}  // namespace

void install_pad_contacts() {
  static std::once_flag once;
  std::call_once(once, [] {
    mujoco_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = pad_box;
  });
}

}  // namespace kumitate
