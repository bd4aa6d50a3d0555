#pragma once
// Marker layouts on the avatar's bodies (rigid markers, body frames, m).
// Placeholders until the skin rig provides skin-driven markers: a skin point
// over a vertebra is modelled as fixed on that vertebra.

#include <vector>

#include "ik/avatar_model.h"

namespace spine {

/// The 18 radio-opaque markers of the 2023 paper (section 2.1) near T1, T4,
/// T7, T10 and L3, on the skin of the back: 75 mm posterior to the body
/// centre (the paper's markers need no palpation; the layout is ours):
/// T1 midline and +-40 mm; T4 midline, +-50 mm and +-100 mm (the two most
/// lateral lie over the scapulae, "T4_LL", "T4_RR"); T7 midline, +-50 mm and
/// 20 mm caudal on the midline; T10 and L3 midline and +-40 mm.
/// Names "<level>_mid", "_L", "_R", "_LL", "_RR", "_low".
std::vector<AvatarMarker> MakeRadioOpaqueMarkerSet();

/// Three non-collinear markers on every body (54): enough to fix each body
/// without regularisation. Names "<body>_a", "_b", "_c".
std::vector<AvatarMarker> MakeBodyTriadMarkerSet();

}  // namespace spine
