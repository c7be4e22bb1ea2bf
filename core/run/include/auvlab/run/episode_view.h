#pragma once
// One episode as view data (JSON) and as a self-contained 3-D page.
//
// The data is built from a scene, the episode's seed and its frames (the motion): the seabed, the
// obstacles in their real shapes (moving ones at their pose in every frame) and the current field are
// those the episode ran in. Two sources use that one builder: a run directory (`auvlab view`,
// app/episode_view.h: the scene from RUN/config.yaml, the frames from RUN/trajectories/episode_N.csv)
// and a live environment (the Python auvlab.Env with render_mode "human", which records a frame after
// reset and after every step). The report's 3-D and footprint views read the same JSON, so the page and
// the figures cannot disagree. The format is described in docs/view.md ("auvlab-episode-view/1").
//
// Thread safety: free functions without shared state; an EpisodeFrames belongs to one thread.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/env/episode_record.h"
#include "auvlab/env/tracking_env.h"

namespace auvlab {

/// An episode's motion, one entry per frame in each vector: the time, the vehicle (x, y, z in the world
/// frame, yaw, pitch), each target (x, y, z, captured 0 or 1) and the clearance.
struct EpisodeFrames {
  std::vector<double> time_s;
  std::vector<std::array<double, 5>> vehicle;
  std::vector<std::vector<std::array<double, 4>>> targets;
  std::vector<double> clearance_m;

  std::size_t size() const { return time_s.size(); }
  void clear();
  /// Appends env's present state: after a step, with that step's result (its clearance); after reset
  /// (step null), with the sensed clearance capped at the sensing range, as a trajectory row has it.
  void append(const TrackingEnv& env, const StepResult* step);
};

/// What ran, for the data's header and the page's title; nothing of it is needed to draw the world.
struct EpisodeViewHeader {
  std::string agent, supervisor, run_dir, git_revision;
  int episode = 0;
  std::uint64_t seed = 0;  // the episode's seed: its current field is rebuilt from it
  EpisodeRecord result;    // the episode's row (so far, for an episode still running)
};

/// The episode's world and motion as JSON text: the scene of `assets`, the current field of
/// header.seed, the motion `frames` (at least one frame; std::invalid_argument otherwise).
std::string episodeViewJson(const std::shared_ptr<const SceneAssets>& assets, const EpisodeViewHeader& header,
                            const EpisodeFrames& frames);

/// JSON text that is safe inside an HTML <script> element whatever its strings hold: every '<', '>', '&',
/// U+2028 and U+2029 as its JSON escape (backslash, u, four hex digits), so that no "</script>" or
/// "<!--" in a name ends or hides the script; it parses to the same value.
std::string scriptSafeJson(const std::string& json_text);

/// The page: the viewer template with three.js, its orbit controls and the episode's data inlined, so it
/// opens offline from a file:// URL.
std::string episodeViewHtml(const std::string& view_json);

/// Where three.js is read from: $AUVLAB_THREE_DIR, else Debian's libjs-three (/usr/share/javascript/three).
std::string threeJsDir();

}  // namespace auvlab
