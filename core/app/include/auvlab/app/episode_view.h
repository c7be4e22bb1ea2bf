#pragma once
// `auvlab view`: one episode of a run directory as data (JSON) and as a self-contained 3-D page, built
// by the episode-view builder of the run layer (run/episode_view.h, which the Python environment's
// render_mode "human" uses too) from RUN/config.yaml and RUN/trajectories/episode_N.csv.
//
// Thread safety: free functions without shared state.

#include <string>
#include <vector>

#include "auvlab/run/episode_view.h"

namespace auvlab {

struct EpisodeViewOptions {
  std::string run_dir;
  int episode = 0;
  std::string html_out;  // empty: RUN/views/episode_NNNNN.html
  std::string json_out;  // non-empty: also write the data as JSON here
  bool html = true;      // false: JSON only (the report asks for that)
};

/// The view data of episode `episode` of a run directory. ConfigError naming the file for a directory
/// that is not a run directory, an episode it does not hold or a trajectory that is cut or malformed.
std::string episodeViewJson(const std::string& run_dir, int episode);

/// Writes the page (and the JSON when asked), atomically; returns the paths written.
std::vector<std::string> writeEpisodeView(const EpisodeViewOptions& options);

}  // namespace auvlab
