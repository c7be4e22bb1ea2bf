#pragma once
// What a grid costs before it runs: `auvlab experiment FILE --dry-run` estimates the core-hours of
// every cell from measured per-agent rates, and `--measure-rates` measures them (short trainings and
// evaluations of each agent of the file on each observation size, on tuning seeds: probes, never a
// reported grid's seeds), or `--rates-from-cells` takes them from a grid's finished cells. The rates live in
// a JSON file beside the experiment files (experiments/rates.json by default), with the revision and command
// that measured them:
//
//   {"format": "auvlab-rates", "version": 1, "revision": "...", "command": "...",
//    "rates": {"dhea_mecd/36": {"train_steps_per_s": 360, "train_fraction": 0.62,
//                               "eval_steps_per_s": 2400, "eval_fraction": 0.55, "episodes": 10}, ...}}
//
// The key is the agent's identity (alias, parameters, supervisor; see rateKey) and the observation
// size; a fraction is the mean episode length over the scene's step limit. A cell's estimate: training
// episodes x train_fraction x max_steps / train rate (once per shared training), plus every
// evaluation (the stages and the final one) at the evaluation rate.
//
// Thread safety: free functions; measureAgentRates forks child processes (call from the main thread).

#include <string>
#include <vector>

#include "auvlab/app/experiment.h"

namespace auvlab {

/// "alias{param=value,...}+supervisor": what a rate is measured for (the label is not part of it).
std::string rateKey(const ExperimentAgent& agent);

/// The estimate as a table: per agent label, its cells and core-hours; the total, and the wall time on
/// `cores` cores (at least the longest cell) and on a 64-core partition. Agents without a measured
/// rate are listed as not counted. ConfigError naming the rates file when it is not one.
std::string gridCostEstimate(const ExperimentConfig& config, const std::vector<ExperimentCell>& cells,
                             const std::string& rates_file, int cores);

/// Measures the rate of every (agent, observation size) of the file into `rates_file` (entries of other
/// agents kept), its runs under WORK/rates/; returns 0, or 2 when a probe fails (its log named).
int measureAgentRates(const ExperimentOptions& options, const ExperimentConfig& config,
                      const PluginRegistry& registry, const std::string& rates_file, int episodes);

/// Rates from the finished cells of the grid directory options.out_dir (which must hold this grid): per
/// (agent, observation size), the steps over the wall time of the cells' trainings and evaluations (a
/// training shared by cells counted once) and their mean fractions, as entries {"source": "cells",
/// "cells": N, ...} in `rates_file` (entries of other agents kept). A long training's rate: what the
/// short probes of measureAgentRates miss (a full replay buffer, later and longer episodes); on a
/// shared machine a wall-clock rate is lower than the cores give, so the estimate is an upper bound.
int ratesFromCells(const ExperimentOptions& options, const ExperimentConfig& config,
                   const PluginRegistry& registry, const std::string& rates_file);

/// The rates file an experiment file uses by default: rates.json beside it.
std::string defaultRatesFile(const std::string& experiment_file);

}  // namespace auvlab
