// Finger-pad contacts for MuJoCo 2.2.2: a pad presses with its face.
//
// MuJoCo's box-box collision takes the separating axis of least overlap as the
// contact normal. A finger pad sunk a fraction of a millimetre into a part
// made of boxes (the inner boxes of real CAD, src/geometry/inner_boxes.rs)
// then gets, wherever one of the part's boxes ends within that depth of the
// pad's edge (a slab of the staircase along a round face, or any box ending
// just past the edge), a normal along the held face instead of across it: a
// contact that pushes the part along the pad. pad_contacts replaces MuJoCo's
// box-box function with one that gives such pairs the pad's face normal (see
// docs/motion.md, "Finger pads").
#pragma once

namespace kumitate {

// The suffix of a geom's name that marks it as a finger pad (src/sim/mjcf.rs
// writes it on the pad box of every finger).
constexpr const char* kPadSuffix = "_pad";

// The MuJoCo geom group of a part's inner boxes (src/sim/mjcf.rs): the pad
// model applies to them only. Exact boxes (polycubes, orthogonal meshes) end
// where the part's faces end, and keep MuJoCo's box-box contacts.
constexpr int kInnerBoxGroup = 1;

// Installs the pad-aware box-box collision function in MuJoCo's collision
// table, once per process (later calls do nothing). Pairs without a pad keep
// MuJoCo's own function.
void install_pad_contacts();

}  // namespace kumitate
