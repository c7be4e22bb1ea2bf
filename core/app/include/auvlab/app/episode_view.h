#pragma once
// `auvlab view`: one episode of a run directory as data (JSON) and as a self-contained 3-D page.
//
// The world is rebuilt from the run's resolved configuration (RUN/config.yaml) and the episode's seed,
// so the seabed, the obstacles in their real shapes (moving ones at their pose in every frame) and the
// current field are those the episode ran in; the motion comes from RUN/trajectories/episode_N.csv.
// The report's 3-D and footprint views read the same JSON, so the page and the figures cannot disagree.
// The format is described in docs/view.md ("auvlab-episode-view/1").
//
// Thread safety: free functions without shared state.

#include <string>
#include <vector>

#include "auvlab/world/collision_world.h"

namespace auvlab {

struct EpisodeViewOptions {
  std::string run_dir;
  int episode = 0;
  std::string html_out;  // empty: RUN/views/episode_NNNNN.html
  std::string json_out;  // non-empty: also write the data as JSON here
  bool html = true;      // false: JSON only (the report asks for that)
};

/// The display surface of a collision shape in its own frame S: primitives tessellated (24 segments
/// around, triangles facing outwards, axes as in CollisionShape), meshes as they are.
TriangleMesh displayMesh(const CollisionShape& shape);

/// The episode's world and motion as JSON text. ConfigError naming the file for a directory that is not
/// a run directory, an episode it does not hold or a trajectory that is cut or malformed.
std::string episodeViewJson(const std::string& run_dir, int episode);

/// JSON text that is safe inside an HTML <script> element whatever its strings hold: every '<', '>', '&',
/// U+2028 and U+2029 as its JSON escape (backslash, u, four hex digits), so that no "</script>" or
/// "<!--" in a name ends or hides the script; it parses to the same value.
std::string scriptSafeJson(const std::string& json_text);

/// The page: the viewer template with three.js, its orbit controls and the episode's data inlined, so it
/// opens offline from a file:// URL.
std::string episodeViewHtml(const std::string& view_json);

/// Where three.js is read from: $AUVLAB_THREE_DIR, else Debian's libjs-three (/usr/share/javascript/three).
std::string threeJsDir();

/// Writes the page (and the JSON when asked), atomically; returns the paths written.
std::vector<std::string> writeEpisodeView(const EpisodeViewOptions& options);

}  // namespace auvlab
