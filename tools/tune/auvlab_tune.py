#!/usr/bin/python3
"""`auvlab tune`: an Optuna study of one learner's declared search space on the tuning seeds.

`auvlab tune SCENE --agent ALIAS ...` checks its input and execs this script with Debian's /usr/bin/python3
(python3-optuna 3.1). The script

  - reads the learner's search space from `auvlab plugins --json` (each parameter's "search": the plugin
    declares it with the parameter, core/config/include/auvlab/config/params.h), less the parameters that
    `--set agent.params.X=V` fixes and those `--search` leaves out;
  - creates or continues an Optuna study in STUDY_DIR/journal.log (JournalStorage over a
    JournalFileStorage: every change is appended to the file, so a study survives any interruption),
    with the TPE sampler (fixed seed) and the median pruner, and enqueues the declared defaults as its
    first trial (a hand-tuned default is one trial of the study, not a privileged entry);
  - runs the trials `--jobs` at a time, each as `auvlab` child processes: `auvlab train` on the training
    seed up to the first evaluation budget, `auvlab run` of that checkpoint on the evaluation seed, the
    objective reported to Optuna as the intermediate value at that budget (the median pruner may stop
    the trial there), `auvlab train --resume` to the next budget, and so on to --episodes;
  - writes STUDY_DIR/trials.csv, study.json and best.yaml after every trial.

Objective (maximized): success_rate + 1e-4 * R / (1 + |R|), with success_rate and R (the mean return) of
the greedy evaluation episodes. The success rate decides; the mean return only breaks ties (the term is
below 1e-4, less than one success in 10,000 episodes).

Stopping: SIGTERM, SIGINT or SIGHUP stop the study. The running trials' processes are told to stop
(auvlab train writes a checkpoint and exits with 5), those trials are marked failed and "interrupted",
and the script exits with 5. `--resume` continues the study: every interrupted trial (or one left
running by a driver that was killed) is run again first with the same parameters, continuing from its
directory; finished trials are kept.

Exit codes: 0 done, 2 bad input (an unknown learner, a parameter that is not searchable, a seed outside
the tuning range, a study directory that holds another study...), 5 stopped by a signal (resumable).
"""

import argparse
import csv
import fcntl
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 5
TIE_WEIGHT = 1e-4
STUDY_NAME = "auvlab-tune"
OBJECTIVE = ("success_rate + 1e-4 * R / (1 + |R|), R = mean_return, of the greedy evaluation episodes "
             "(maximized: the success rate decides, the mean return breaks ties)")


class BadInput(Exception):
    """An input the study refuses: exit 2 with the message."""


# ---------------------------------------------------------------------------------------------------
# Pure parts (tested in tests/integration/python/test_tune.py)


class Param:
    """A searched parameter: its name, type ("real", "int", "bool", "string"), default and search space
    ({"low", "high", "log"} or {"choices"}), as `auvlab plugins --json` gives them."""

    def __init__(self, name, type_, default, search):
        self.name = name
        self.type = type_
        self.default = default
        self.search = search

    def __repr__(self):
        return f"Param({self.name!r}, {self.type!r}, {self.default!r}, {self.search!r})"

    @property
    def is_range(self):
        return "choices" not in self.search

    def typed(self, text):
        """A value as written by auvlab (a string) in this parameter's Python type."""
        if self.type == "real":
            return float(text)
        if self.type == "int":
            return int(round(float(text)))
        if self.type == "bool":
            return text == "true"
        return text

    def default_value(self):
        return self.typed(self.default)

    def choices(self):
        return [self.typed(c) for c in self.search["choices"]]

    def suggest(self, trial):
        """This parameter's value in an Optuna trial (the enqueued one's, or the sampler's)."""
        log = bool(self.search.get("log", False))
        if self.type == "real":
            return trial.suggest_float(self.name, float(self.search["low"]), float(self.search["high"]), log=log)
        if self.type == "int":
            return trial.suggest_int(self.name, int(self.search["low"]), int(self.search["high"]), log=log)
        return trial.suggest_categorical(self.name, self.choices())

    def describe(self):
        if self.is_range:
            return f"[{self.search['low']}, {self.search['high']}]" + (" log" if self.search.get("log") else "")
        return "{" + ", ".join(self.search["choices"]) + "}"


def learner_entry(plugins, alias):
    """The learner `alias` of `auvlab plugins --json`'s output; BadInput when there is none."""
    learners = [p for p in plugins.get("plugins", []) if p.get("kind") == "learner"]
    for p in learners:
        if p.get("alias") == alias:
            return p
    known = ", ".join(p.get("alias", "?") for p in learners) or "(none)"
    raise BadInput(f"unknown learner '{alias}'; learners: {known}")


def search_space(plugins, alias, only=None, fixed=()):
    """The parameters a study of learner `alias` searches, in declaration order: those whose declaration
    has a search space, less the `fixed` names, and only the names in `only` when it is given (each of
    them must be searchable and not fixed)."""
    entry = learner_entry(plugins, alias)
    declared = {d["name"]: d for d in entry.get("params", [])}
    searchable = [d["name"] for d in entry.get("params", []) if d.get("search")]
    if only:
        for name in only:
            if name not in declared:
                raise BadInput(f"--search: learner '{alias}' declares no parameter '{name}'; "
                               f"searchable: {', '.join(searchable) or '(none)'}")
            if name not in searchable:
                raise BadInput(f"--search: parameter '{name}' of learner '{alias}' is not searchable (it declares "
                               f"no search space); searchable: {', '.join(searchable) or '(none)'}")
            if name in fixed:
                raise BadInput(f"--search: parameter '{name}' is also fixed by --set agent.params.{name}")
        names = [n for n in searchable if n in only]
    else:
        names = [n for n in searchable if n not in fixed]
    for name in fixed:
        if name not in declared:
            raise BadInput(f"--set agent.params.{name}: learner '{alias}' declares no parameter '{name}'")
    if not names:
        raise BadInput(f"learner '{alias}' has nothing to search (searchable: {', '.join(searchable) or '(none)'}"
                       f"{'; fixed: ' + ', '.join(fixed) if fixed else ''})")
    return [Param(n, declared[n]["type"], declared[n]["default"], declared[n]["search"]) for n in names]


def search_space_markdown(plugins):
    """docs/tuning.md's table of every learner's search space, from `auvlab plugins --json`'s output:
    one row per learner, each searched parameter with its range (log: log-uniform) or its choices and
    its declared default."""
    rows = ["| learner | searched parameters: range (default) |", "|---|---|"]
    for p in plugins.get("plugins", []):
        if p.get("kind") != "learner":
            continue
        cells = []
        for d in p.get("params", []):
            sp = d.get("search")
            if not sp:
                continue
            if "choices" in sp:
                space = "{" + ", ".join(sp["choices"]) + "}"
            else:
                space = f"[{_short(sp['low'])}, {_short(sp['high'])}]" + (" log" if sp.get("log") else "")
            cells.append(f"`{d['name']}` {space} ({d['default']})")
        rows.append(f"| `{p['alias']}` | " + ("; ".join(cells) or "(none)") + " |")
    return "\n".join(rows) + "\n"


def _short(x):
    return f"{x:g}" if isinstance(x, float) else str(x)


def cli_value(param, value):
    """A value as `--set agent.params.X=VALUE` takes it."""
    if param.type == "bool":
        return "true" if value else "false"
    if param.type == "int":
        return str(int(value))
    if param.type == "real":
        return repr(float(value))
    return str(value)


def yaml_scalar(value):
    """A parameter value as a YAML flow scalar of the same type (floats keep their exact repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = repr(value)
        if "e" in text and "." not in text.split("e")[0]:  # 1e-05: YAML 1.1 readers want a dot
            mantissa, exponent = text.split("e")
            text = mantissa + ".0e" + exponent
        return text
    text = str(value)
    plain = text and all(c.isalnum() or c in "_-." for c in text) and not text[0] in "-." and \
        text.lower() not in ("true", "false", "yes", "no", "on", "off", "null", "~")
    return text if plain else json.dumps(text)


def best_entry_yaml(label, name, params, comments=()):
    """An experiment file's agent entry, `- {label: L, name: N, params: {k: v, ...}}`, after `# ` comment
    lines: what best.yaml holds."""
    lines = [f"# {c}" for c in comments]
    body = ", ".join(f"{k}: {yaml_scalar(v)}" for k, v in params.items())
    lines.append(f"- {{label: {label}, name: {name}, params: {{{body}}}}}")
    return "\n".join(lines) + "\n"


def objective(summary):
    """The trial's value from an evaluation's summary.json (the module docstring states it)."""
    r = float(summary["mean_return"])
    return float(summary["success_rate"]) + TIE_WEIGHT * r / (1.0 + abs(r))


def eval_points(text, episodes):
    """The budgets at which a trial is evaluated: `text` ("50,100,...") or, when empty, a quarter, a half,
    three quarters and all of `episodes`; increasing, and always ending at `episodes`."""
    if not text:
        points = {max(1, round(episodes * k / 4)) for k in range(1, 5)}
    else:
        points = set()
        for word in text.split(","):
            word = word.strip()
            if not word:
                continue
            if not word.isdigit() or int(word) < 1:
                raise BadInput(f"--eval-at: '{word}' is not a positive number of episodes")
            if int(word) > episodes:
                raise BadInput(f"--eval-at: {word} is beyond --episodes {episodes}")
            points.add(int(word))
    points.add(episodes)
    return sorted(points)


def trial_note(trial):
    notes = []
    attrs = trial.user_attrs
    if attrs.get("defaults"):
        notes.append("the declared defaults")
    if "retry_of" in attrs:
        notes.append(f"rerun of trial {attrs['retry_of']}")
    if attrs.get("interrupted"):
        notes.append("interrupted")
    if attrs.get("error"):
        notes.append(attrs["error"])
    return "; ".join(notes)


def trials_csv(trials, params, steps):
    """trials.csv: one row per trial (number, state, value, the objective at each budget in `steps`,
    every searched parameter, the success rate and mean return at the last budget reached, seconds, a
    note)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["number", "state", "value"] + [f"value_at_{s}" for s in steps] + [p.name for p in params] +
               ["success_rate", "mean_return", "episodes", "duration_s", "note"])
    by_name = {p.name: p for p in params}
    for t in sorted(trials, key=lambda t: t.number):
        last = t.user_attrs.get("last_eval", {})
        duration = ""
        if t.datetime_start is not None and t.datetime_complete is not None:
            duration = f"{(t.datetime_complete - t.datetime_start).total_seconds():.1f}"
        w.writerow([t.number, t.state.name, "" if t.value is None else repr(t.value)] +
                   ["" if s not in t.intermediate_values else repr(t.intermediate_values[s]) for s in steps] +
                   [cli_value(by_name[n], t.params[n]) if n in t.params else "" for n in by_name] +
                   [last.get("success_rate", ""), last.get("mean_return", ""), last.get("episodes", ""),
                    duration, trial_note(t)])
    return out.getvalue()


def best_trial(trials):
    """The complete trial of the highest value (the earlier of equal ones), or None."""
    from optuna.trial import TrialState

    done = [t for t in trials if t.state == TrialState.COMPLETE and t.value is not None]
    return max(done, key=lambda t: (t.value, -t.number)) if done else None


def counted(trial):
    """Whether a finished trial counts towards --trials: complete, pruned, or failed by the learner
    (an interrupted trial does not: it runs again)."""
    from optuna.trial import TrialState

    if trial.state in (TrialState.COMPLETE, TrialState.PRUNED):
        return True
    return trial.state == TrialState.FAIL and not trial.user_attrs.get("interrupted")


def repair_journal(path):
    """A journal as a driver killed outright may leave it, made readable again (the caller holds the
    study's lock, so no other process writes it): Optuna's lock file of the journal is removed (only a
    dead writer can have left it) and a last line cut off in its write is dropped."""
    lock = path + ".lock"
    if os.path.lexists(lock):
        log(f"removing {lock}, left by a driver that was killed")
        os.unlink(lock)
    if os.path.islink(path):
        raise BadInput(f"{path} is a symbolic link; a study's journal must be a file of its own")
    with open(path, "rb+") as f:
        data = f.read()
        first = data.split(b"\n", 1)[0]
        try:
            is_journal = "op_code" in json.loads(first)
        except (ValueError, TypeError):  # or the first entry itself cut off in its write
            is_journal = b"\n" not in data and data.startswith(b'{"op_code"')
        if not is_journal:  # checked before anything is cut: a file of someone else's is left whole
            raise BadInput(f"{path} is not an Optuna journal (its first line is no journal entry); left as it is")
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1
            log(f"{path}: dropping a last line cut off in its write ({len(data) - keep} bytes)")
            f.truncate(keep)


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------------
# The study


def log(message):
    print(f"tune: {message}", file=sys.stderr, flush=True)


class Study:
    def __init__(self, args):
        import optuna

        self.optuna = optuna
        self.args = args
        self.dir = os.path.abspath(args.out)
        self.plugin_args = [a for lib in args.plugin for a in ("--plugin", lib)]
        self.lock = threading.RLock()  # every call into Optuna, and the records
        self.stop = threading.Event()
        self.children = set()
        self.fixed = {}
        self.scene_overrides = []
        for ov in args.set:
            key, eq, value = ov.partition("=")
            if not eq:
                raise BadInput(f"--set {ov}: expected KEY.PATH=VALUE")
            if key.startswith("agent.params."):
                self.fixed[key[len("agent.params."):]] = value
            elif key == "agent.name":
                raise BadInput("--set agent.name: the learner is --agent")
            else:
                self.scene_overrides.append(ov)
        self.scene = os.path.abspath(args.scene)  # the children's; their run directories record it
        self.steps = eval_points(args.eval_at, args.episodes)
        self.warmup = args.warmup_episodes if args.warmup_episodes is not None else args.episodes // 3
        self.jobs = args.jobs or len(os.sched_getaffinity(0))
        low, high = args.tuning_seeds
        for flag, seed in (("--train-seed", args.train_seed), ("--eval-seed", args.eval_seed)):
            if not low <= seed <= high:
                raise BadInput(f"{flag} {seed} is outside the tuning seeds [{low}, {high}]")
        if args.train_seed == args.eval_seed:
            raise BadInput("--train-seed and --eval-seed are equal: the evaluation episodes would be training "
                           "episodes")
        self.train_seed_param = "seed" not in self.fixed
        if not self.train_seed_param:
            try:
                fixed_seed = int(self.fixed["seed"])
            except ValueError:
                fixed_seed = -1
            if not low <= fixed_seed <= high:
                raise BadInput(f"--set agent.params.seed={self.fixed['seed']}: the learner's seed of a study must be in "
                               f"the tuning seeds [{low}, {high}] too")

    # -- auvlab -------------------------------------------------------------------------------------

    def auvlab(self, *argv):
        return [self.args.auvlab] + self.plugin_args + list(argv)

    def query(self, *argv):
        r = subprocess.run(self.auvlab(*argv), capture_output=True, text=True)
        return r.returncode, r.stdout, r.stderr

    def prepare(self):
        rc, out, err = self.query("plugins", "--json")
        if rc != 0:
            raise RuntimeError(f"auvlab plugins --json failed (exit {rc}): {err.strip()}")
        plugins = json.loads(out)
        only = [w.strip() for w in self.args.search.split(",") if w.strip()] if self.args.search else None
        self.params = search_space(plugins, self.args.agent, only, tuple(self.fixed))
        declared = {d["name"]: d for d in learner_entry(plugins, self.args.agent)["params"]}
        if "seed" not in declared:
            self.train_seed_param = False
        # The scene with every override and the fixed parameters, checked as a run would check them.
        check = ["validate", self.scene, "--set", f"agent.name={self.args.agent}"]
        for ov in self.overrides():
            check += ["--set", ov]
        rc, out, err = self.query(*check)
        if rc != 0 and rc != EXIT_BAD_INPUT:
            raise RuntimeError(f"auvlab validate failed (exit {rc}): {err.strip()}")
        if rc != 0:
            raise BadInput(f"{self.args.scene} with {' '.join(self.overrides())}: {err.strip() or out.strip()}")
        rc, out, _ = self.query("--version")
        self.version = out.strip().splitlines()[0] if rc == 0 and out.strip() else "unknown"
        self.revision = self.version.split("revision ")[-1].rstrip(")") if "revision " in self.version else ""

    def overrides(self, params=None):
        """The --set values of a trial's processes: scene overrides, fixed and searched parameters."""
        out = list(self.scene_overrides)
        out += [f"agent.params.{k}={v}" for k, v in self.fixed.items()]
        if params:
            by_name = {p.name: p for p in self.params}
            out += [f"agent.params.{k}={cli_value(by_name[k], v)}" for k, v in params.items()]
        if self.train_seed_param:
            out.append(f"agent.params.seed={self.args.train_seed}")
        return out

    # -- settings -----------------------------------------------------------------------------------

    def settings(self):
        """What a study is (compared on --resume): changing any of it would mix two studies."""
        return {
            "agent": self.args.agent,
            "scene": os.path.abspath(self.args.scene),
            "overrides": self.scene_overrides,
            "fixed": self.fixed,
            "episodes": self.args.episodes,
            "eval_at": self.steps,
            "eval_episodes": self.args.eval_episodes,
            "train_seed": self.args.train_seed,
            "eval_seed": self.args.eval_seed,
            "search_space": [{"name": p.name, "type": p.type, "default": p.default, "search": p.search}
                             for p in self.params],
            "sampler_seed": self.args.sampler_seed,
            "startup_trials": self.args.startup_trials,
            "warmup_episodes": self.warmup,
            "objective": OBJECTIVE,
        }

    def open(self):
        optuna = self.optuna
        journal = os.path.join(self.dir, "journal.log")
        exists = os.path.exists(journal)
        if os.path.lexists(self.dir) and not os.path.isdir(self.dir):
            raise BadInput(f"{self.dir}: --out is not a folder; give a new or empty folder")
        if exists and not self.args.resume:
            raise BadInput(f"{self.dir} holds a study (journal.log): --resume continues it, or choose another --out")
        if os.path.isdir(self.dir) and not exists and set(os.listdir(self.dir)) - {"trials", "tune.lock"}:
            raise BadInput(f"{self.dir} is not empty and holds no study (journal.log)")
        trials = os.path.join(self.dir, "trials")
        if os.path.islink(trials):
            raise BadInput(f"{trials} is a symbolic link; the trials' run directories must lie in the study's folder")
        os.makedirs(trials, exist_ok=True)
        # One driver per study: the lock is the kernel's, so it goes with a driver killed outright.
        self.lock_fd = os.open(os.path.join(self.dir, "tune.lock"), os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise BadInput(f"{self.dir} is in use by another auvlab tune (pid "
                           f"{os.pread(self.lock_fd, 32, 0).decode(errors='replace').strip() or '?'})")
        os.ftruncate(self.lock_fd, 0)
        os.pwrite(self.lock_fd, f"{os.getpid()}\n".encode(), 0)
        exists = os.path.exists(journal) and os.path.getsize(journal) > 0  # under the lock, again
        if exists and not self.args.resume:
            raise BadInput(f"{self.dir} holds a study (journal.log): --resume continues it, or choose another --out")
        if exists:
            repair_journal(journal)
        storage = optuna.storages.JournalStorage(optuna.storages.JournalFileStorage(journal))
        previous = 0
        if exists:
            try:
                sid = storage.get_study_id_from_name(STUDY_NAME)
                previous = len(storage.get_all_trials(sid, deepcopy=False))
            except KeyError:
                raise BadInput(f"{journal} holds no study named {STUDY_NAME} (not written by auvlab tune)")
        # A resumed session draws from seed + the trials so far: the same seed again would repeat the
        # first session's random draws.
        self.session_seed = self.args.sampler_seed + previous
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            self.sampler = optuna.samplers.TPESampler(seed=self.session_seed,
                                                      n_startup_trials=self.args.startup_trials,
                                                      multivariate=True, constant_liar=True)
        self.pruner = optuna.pruners.MedianPruner(n_startup_trials=self.args.startup_trials,
                                                  n_warmup_steps=self.warmup, interval_steps=1)
        self.study = optuna.create_study(study_name=STUDY_NAME, storage=storage, sampler=self.sampler,
                                         pruner=self.pruner, direction="maximize", load_if_exists=True)
        mine = json.loads(json.dumps(self.settings()))
        theirs = self.study.user_attrs.get("settings")
        if theirs is None and previous:
            raise BadInput(f"{journal} was not written by auvlab tune")
        if theirs is not None:
            changed = [k for k in mine if theirs.get(k) != mine[k]]
            if changed:
                k = changed[0]
                raise BadInput(f"--resume: the study in {self.dir} has {k} = {json.dumps(theirs.get(k))}, "
                               f"this command {json.dumps(mine[k])} (a study keeps its settings; use another --out)")
        else:
            self.study.set_user_attr("settings", mine)
        if not any(t.user_attrs.get("defaults") for t in self.study.get_trials(deepcopy=False)):
            self.study.enqueue_trial({p.name: p.default_value() for p in self.params},
                                     user_attrs={"defaults": True})
        sessions = list(self.study.user_attrs.get("sessions", []))
        sessions.append({"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "sampler_seed": self.session_seed,
                         "jobs": self.jobs, "trials": self.args.trials, "auvlab": self.version})
        self.study.set_user_attr("sessions", sessions)
        self.recover()

    def recover(self):
        """Trials left running by a driver that was killed are failed and interrupted; every interrupted
        trial without a rerun gets one, enqueued with its parameters (it runs first)."""
        TrialState = self.optuna.trial.TrialState
        storage = self.study._storage
        for t in self.study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            log(f"trial {t.number} was left running: failed and interrupted; it runs again")
            storage.set_trial_user_attr(t._trial_id, "interrupted", True)
            storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
        trials = self.study.get_trials(deepcopy=False)
        rerun = {t.user_attrs["retry_of"] for t in trials if "retry_of" in t.user_attrs}
        for t in trials:
            if t.state == TrialState.FAIL and t.user_attrs.get("interrupted") and t.number not in rerun:
                attrs = {"retry_of": t.number}
                if t.user_attrs.get("defaults"):
                    attrs["defaults"] = True
                self.study.enqueue_trial(dict(t.params), user_attrs=attrs)

    # -- records ------------------------------------------------------------------------------------

    def write_records(self):
        with self.lock:
            trials = self.study.get_trials(deepcopy=True)
            write_atomic(os.path.join(self.dir, "trials.csv"), trials_csv(trials, self.params, self.steps))
            best = best_trial(trials)
            TrialState = self.optuna.trial.TrialState
            counts = {s.name.lower(): sum(t.state == s for t in trials) for s in TrialState}
            counts["interrupted"] = sum(bool(t.user_attrs.get("interrupted")) for t in trials)
            counts["counted"] = sum(counted(t) for t in trials)
            record = {
                "agent": self.args.agent,
                "scene": self.args.scene,
                "scene_path": os.path.abspath(self.args.scene),
                "overrides": self.scene_overrides,
                "fixed_params": self.fixed,
                "trials": self.args.trials,
                "episodes": self.args.episodes,
                "eval_at": self.steps,
                "eval_episodes": self.args.eval_episodes,
                "seeds": {"train": self.args.train_seed, "eval": self.args.eval_seed,
                          "learner_seed_param": self.args.train_seed if self.train_seed_param else None,
                          "tuning_range": list(self.args.tuning_seeds)},
                "search_space": self.settings()["search_space"],
                "sampler": {"name": "TPESampler", "seed": self.args.sampler_seed,
                            "n_startup_trials": self.args.startup_trials, "multivariate": True,
                            "constant_liar": True,
                            "note": "a resumed session is seeded with seed + the trials before it"},
                "pruner": {"name": "MedianPruner", "n_startup_trials": self.args.startup_trials,
                           "n_warmup_steps": self.warmup, "interval_steps": 1,
                           "steps": "training episodes; pruning is checked at every eval_at but the last"},
                "objective": OBJECTIVE,
                "direction": "maximize",
                "counts": counts,
                "best": None if best is None else {
                    "number": best.number, "value": best.value,
                    "params": {p.name: best.params[p.name] for p in self.params if p.name in best.params},
                    "success_rate": best.user_attrs.get("last_eval", {}).get("success_rate"),
                    "mean_return": best.user_attrs.get("last_eval", {}).get("mean_return"),
                    "note": trial_note(best)},
                "auvlab": self.version,
                "revision": self.revision,
                "optuna": self.optuna.__version__,
                "sessions": self.study.user_attrs.get("sessions", []),
                "files": {"journal": "journal.log", "trials": "trials.csv", "best": "best.yaml",
                          "trial_dirs": "trials/NNNN/{train,eval-E,log.txt}"},
            }
            write_atomic(os.path.join(self.dir, "study.json"), json.dumps(record, indent=2) + "\n")
            path = os.path.join(self.dir, "best.yaml")
            if best is None:
                return
            # The learner's seed is the cell's in an experiment (its seed), so it is not part of the entry.
            params = {k: self.fixed_typed(k, v) for k, v in self.fixed.items() if k != "seed"}
            params.update({p.name: best.params[p.name] for p in self.params})
            comments = [
                f"auvlab tune study {self.dir}: {self.args.agent} on {self.args.scene}, best of {counts['counted']} "
                f"trials: trial {best.number} ({trial_note(best) or 'sampled'}), objective {best.value:.6g}",
                f"(greedy success {best.user_attrs.get('last_eval', {}).get('success_rate')} over "
                f"{self.args.eval_episodes} episodes of seed {self.args.eval_seed} after {self.args.episodes} "
                f"training episodes on seed {self.args.train_seed}; {self.version})",
            ]
            if self.scene_overrides:
                comments.append("the study's scene overrides (not part of the entry): " +
                                " ".join(self.scene_overrides))
            write_atomic(path, best_entry_yaml(self.args.agent, self.args.agent, params, comments))

    def fixed_typed(self, name, text):
        """A fixed value (text from --set) in the YAML type its declaration gives, when it parses."""
        for conv in (int, float):
            try:
                return conv(text)
            except ValueError:
                pass
        if text in ("true", "false"):
            return text == "true"
        return text

    # -- trials -------------------------------------------------------------------------------------

    def spawn(self, argv, log_path):
        """Runs one auvlab process to its end with its output appended to the trial's log; its exit code
        (negative: the signal that ended it). None when the study is stopping and nothing was started."""
        env = dict(os.environ, AUVLAB_STOP_WITH_PARENT=str(os.getpid()))
        with open(log_path, "a") as out:
            out.write("$ " + " ".join(argv) + "\n")
            out.flush()
            with self.lock:
                if self.stop.is_set():
                    return None
                p = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env)
                self.children.add(p)
            try:
                return p.wait()
            finally:
                with self.lock:
                    self.children.discard(p)

    def trial_dir(self, number):
        return os.path.join(self.dir, "trials", f"{number:04d}")

    def run_trial(self, trial, index):
        TrialState = self.optuna.trial.TrialState
        with self.lock:
            params = {}
            for p in self.params:
                params[p.name] = p.suggest(trial)
            attrs = dict(trial.user_attrs)
        tdir = self.trial_dir(trial.number)
        if "retry_of" in attrs:  # an interrupted trial's directory: its training continues
            old = self.trial_dir(attrs["retry_of"])
            if os.path.isdir(old) and not os.path.exists(tdir):
                os.rename(old, tdir)
        os.makedirs(tdir, exist_ok=True)
        logf = os.path.join(tdir, "log.txt")
        shown = " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={yaml_scalar(v)}"
                         for k, v in params.items())
        note = trial_note(trial) if (attrs.get("defaults") or "retry_of" in attrs) else ""
        log(f"trial {index}/{self.args.trials} started (number {trial.number}{', ' + note if note else ''}): {shown}")
        overrides = [a for ov in self.overrides(params) for a in ("--set", ov)]
        train_dir = os.path.join(tdir, "train")
        value = None
        try:
            for step in self.steps:
                if self.trained_episodes(train_dir) < step:
                    argv = self.auvlab("train", self.scene, "--agent", self.args.agent, "--seed",
                                       str(self.args.train_seed), "--episodes", str(step), "--out", train_dir,
                                       "--quiet", *overrides)
                    if os.path.exists(os.path.join(train_dir, "episodes.csv")):
                        argv.insert(argv.index("--quiet"), "--resume")
                    self.check(self.spawn(argv, logf), "train", logf)
                summary = self.evaluate(tdir, train_dir, step, overrides, logf)
                value = objective(summary)
                last = {"episodes": step, "success_rate": summary["success_rate"],
                        "mean_return": summary["mean_return"], "collision_rate": summary.get("collision_rate")}
                with self.lock:
                    trial.report(value, step)
                    trial.set_user_attr("last_eval", last)
                    prune = step != self.steps[-1] and trial.should_prune()
                log(f"trial {trial.number} at {step} episodes: success {summary['success_rate']:.3f}, mean return "
                    f"{summary['mean_return']:.2f}, objective {value:.6g}")
                if prune:
                    with self.lock:
                        self.study.tell(trial, state=TrialState.PRUNED)
                    log(f"trial {trial.number} pruned at {step} episodes (below the median of the trials there)")
                    self.cleanup(tdir)
                    return
            with self.lock:
                self.study.tell(trial, value)
                best = best_trial(self.study.get_trials(deepcopy=False))
            log(f"trial {trial.number} finished: objective {value:.6g} (best: trial {best.number}, {best.value:.6g})")
            self.cleanup(tdir)
        except Interrupted:
            with self.lock:
                trial.set_user_attr("interrupted", True)
                self.study.tell(trial, state=TrialState.FAIL)
            log(f"trial {trial.number} interrupted (--resume runs it again, continuing from {tdir})")
        except TrialFailed as e:
            with self.lock:
                trial.set_user_attr("error", str(e))
                self.study.tell(trial, state=TrialState.FAIL)
            log(f"trial {trial.number} failed: {e}")
            self.cleanup(tdir)
        except Exception as e:  # a bug here: the trial is not the learner's fault, rerun it
            with self.lock:
                trial.set_user_attr("interrupted", True)
                trial.set_user_attr("error", f"{type(e).__name__}: {e}")
                self.study.tell(trial, state=TrialState.FAIL)
            log(f"trial {trial.number}: internal error {type(e).__name__}: {e}")
            raise
        finally:
            self.write_records()

    def check(self, rc, stage, logf):
        if rc is None or (rc == EXIT_INTERRUPTED or rc < 0) and self.stop.is_set():
            raise Interrupted()
        if rc == EXIT_INTERRUPTED:  # told to stop by someone else (the terminal, Slurm)
            self.stop.set()
            raise Interrupted()
        if rc != 0:
            raise TrialFailed(f"{stage} exited with {rc} (log {logf})")

    @staticmethod
    def trained_episodes(train_dir):
        try:
            with open(os.path.join(train_dir, "summary.json")) as f:
                return int(json.load(f).get("episodes", 0))
        except (OSError, ValueError):
            return 0

    def evaluate(self, tdir, train_dir, step, overrides, logf):
        """The summary of the greedy evaluation after `step` training episodes (run, or read when a
        rerun trial already has it)."""
        eval_dir = os.path.join(tdir, f"eval-{step}")
        summary_path = os.path.join(eval_dir, "summary.json")
        try:
            with open(summary_path) as f:
                summary = json.load(f)
            if summary.get("episodes") == self.args.eval_episodes:
                return summary
        except (OSError, ValueError):
            pass
        ckpt_dir = os.path.join(train_dir, "checkpoints")
        with open(os.path.join(ckpt_dir, "latest")) as f:
            name = f.read().strip()
        if not name.startswith("ckpt-") or int(name[5:]) != step:
            raise TrialFailed(f"the latest checkpoint of {train_dir} is {name}, not that of episode {step}")
        shutil.rmtree(eval_dir, ignore_errors=True)  # a part of an evaluation (of a moved trial) is redone
        argv = self.auvlab("run", self.scene, "--agent", self.args.agent, "--checkpoint",
                           os.path.join(ckpt_dir, name), "--episodes", str(self.args.eval_episodes), "--seed",
                           str(self.args.eval_seed), "--out", eval_dir, "--no-trajectories", "--quiet", *overrides)
        self.check(self.spawn(argv, logf), "run", logf)
        with open(summary_path) as f:
            return json.load(f)

    def cleanup(self, tdir):
        if not self.args.keep_checkpoints:
            shutil.rmtree(os.path.join(tdir, "train", "checkpoints"), ignore_errors=True)

    # -- the loop -----------------------------------------------------------------------------------

    def run(self):
        workers = []
        with self.lock:
            done = sum(counted(t) for t in self.study.get_trials(deepcopy=False))
        started = done
        if done >= self.args.trials:
            log(f"the study holds {done} trials (--trials {self.args.trials}): nothing to run")
        errors = []

        def work(trial, index):
            try:
                self.run_trial(trial, index)
            except Exception as e:  # noqa: BLE001 (reported by the loop)
                errors.append(e)
                self.stop.set()

        forwarded = False
        while True:
            workers = [w for w in workers if w.is_alive()]
            if self.stop.is_set():
                if not forwarded:
                    forwarded = True
                    with self.lock:
                        for p in list(self.children):
                            try:
                                p.send_signal(signal.SIGTERM)
                            except ProcessLookupError:
                                pass
                if not workers:
                    break
            elif started < self.args.trials and len(workers) < self.jobs:
                with self.lock:
                    trial = self.study.ask()
                started += 1
                w = threading.Thread(target=work, args=(trial, started), daemon=True)
                w.start()
                workers.append(w)
                continue
            elif not workers:
                break
            time.sleep(0.1)
        self.write_records()
        if errors:
            raise errors[0]
        if self.stop.is_set():
            log(f"stopped; `auvlab tune ... --out {self.dir} --resume` continues the study")
            return EXIT_INTERRUPTED
        best = best_trial(self.study.get_trials(deepcopy=False))
        if best is None:
            log("no trial completed")
        else:
            log(f"best: trial {best.number}, objective {best.value:.6g}; {os.path.join(self.dir, 'best.yaml')}")
        return EXIT_OK


class Interrupted(Exception):
    """The study is stopping: the trial runs again on --resume."""


class TrialFailed(Exception):
    """An auvlab process of the trial failed (a diverged learner): the trial counts, failed."""


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="auvlab tune", description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--auvlab", required=True, help="the auvlab binary")
    ap.add_argument("--agent", required=True)
    ap.add_argument("--trials", type=int, default=16)
    ap.add_argument("--episodes", type=int, required=True)
    ap.add_argument("--eval-at", default="")
    ap.add_argument("--eval-episodes", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--search", default="")
    ap.add_argument("--train-seed", type=int, default=900001)
    ap.add_argument("--eval-seed", type=int, default=990001)
    ap.add_argument("--sampler-seed", type=int, default=1)
    ap.add_argument("--startup-trials", type=int, default=5)
    ap.add_argument("--warmup-episodes", type=int, default=None)
    ap.add_argument("--keep-checkpoints", action="store_true")
    ap.add_argument("--tuning-seeds", default="900000,999999",
                    type=lambda s: tuple(int(x) for x in s.split(",")))
    ap.add_argument("--plugin", action="append", default=[])
    ap.add_argument("--set", action="append", default=[])
    args = ap.parse_args(argv)
    for flag, v, lo in (("--trials", args.trials, 1), ("--episodes", args.episodes, 1),
                        ("--eval-episodes", args.eval_episodes, 1), ("--jobs", args.jobs, 0),
                        ("--startup-trials", args.startup_trials, 0)):
        if v < lo:
            raise BadInput(f"{flag} must be at least {lo}, got {v}")
    return args


def main(argv):
    try:
        args = parse_args(argv)
    except BadInput as e:
        print(f"error: tune: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    study = None

    def on_signal(sig, _frame):
        if study is not None:
            study.stop.set()
        else:
            raise KeyboardInterrupt

    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        if signal.getsignal(sig) != signal.SIG_IGN:
            signal.signal(sig, on_signal)
    try:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study = Study(args)
        study.prepare()
        study.open()
        log(f"study {study.dir}: {args.agent} on {args.scene}, {args.trials} trials of {args.episodes} episodes "
            f"(evaluated at {','.join(map(str, study.steps))} on {args.eval_episodes} episodes), {study.jobs} at a "
            f"time; searching " + ", ".join(f"{p.name} {p.describe()}" for p in study.params))
        return study.run()
    except BadInput as e:
        print(f"error: tune: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("stopped: tune: before the study started", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (RuntimeError, OSError) as e:
        print(f"internal error: tune: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
