"""Learned teams for full matches: MLP, LSTM and DAgger players cloned from a hand-coded team.

``record`` plays matches of a hand-coded team (``teachers.teams``) and keeps, for every player and
cycle in play, its observation (``sim.soccer_v0``'s 87-value vector of its own view) and the
teacher's command for it, as one sequence per player between two kick-offs. ``train`` fits the
thesis's 100-50 networks (``agents.hfo.models``: ``mlp`` on single cycles, ``lstm`` on segments of
``segment`` cycles) with the typed action encoding (``agents.hfo.encoding``: the command's type,
its power as a class and an offset, its direction as sine and cosine), either per role (the
goalie's own network, one shared by the field players) or one network shared by all. ``dagger``
(Ross et al. 2011, as the thesis uses it) lets the learned team play against the teacher, labels
the states its players reach with the teacher's command for the same view, adds them to the data
and trains again.

``LearnedTeam`` plays a checkpoint: each player decides from its own observation (an LSTM player
from its own history since the last kick-off). The ``move`` command before a kick-off and after a
goal is not learned (it is legal only there, and the recordings leave those cycles out): the
players take the formation's kick-off places, as the hand-coded teams do.

    python -m agents.match_team --out runs/teams/mlp_roles.pt [--model lstm] [--shared] [--dagger 2]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from agents.hfo.encoding import make_encoding
from agents.hfo.models import make_model
from agents.hfo.train import _pad
from sim.actions import Action, sanitize
from sim.match import LEFT, RIGHT, MatchRules, PlayMode
from sim.match_game import MatchGame, Move, PlayerView, _safe
from sim.params import ConfigError, ServerParams
from sim.soccer_v0 import observe_team
from sim.trial import trial_seed
from teachers.teams import TEAMS, FormationTeam, make_team

KIND = "touchline-match-team"
ROLES = ("goalie", "field")
MODELS = ("mlp", "lstm")
_PLACING = {PlayMode.BEFORE_KICK_OFF, PlayMode.AFTER_GOAL_L, PlayMode.AFTER_GOAL_R}

Sequences = dict[str, list[tuple[np.ndarray, np.ndarray]]]  #: role -> [(observations (T, 87), commands (T, 3))]


def record(
    teacher: str = "formation",
    matches: int = 2,
    half_time: int = 3000,
    seed: int = 0,
    learner: LearnedTeam | None = None,
) -> Sequences:
    """Each player's sequences of (observation, teacher's command) over ``matches`` matches.

    Without ``learner`` the teacher plays itself and both sides are recorded. With it the learner
    plays the left side against the teacher (the right side in odd matches) and only its players'
    states are recorded, labelled with what the teacher would command in the same view (DAgger).
    """
    if teacher not in TEAMS:
        raise ConfigError(f"unknown teacher {teacher!r}; teams: {', '.join(TEAMS)}")
    params = ServerParams()
    rules = MatchRules(half_time=half_time, nr_extra_halfs=0)
    sequences: Sequences = {role: [] for role in ROLES}
    for k in range(matches):
        match_seed = trial_seed(seed, k)
        game = MatchGame(rules=rules, seed=match_seed)
        learner_side = (LEFT if k % 2 == 0 else RIGHT) if learner is not None else None
        teams = {side: (learner if side == learner_side else make_team(teacher)) for side in (LEFT, RIGHT)}
        labeller = make_team(teacher)
        for offset, side in enumerate((LEFT, RIGHT)):
            teams[side].reset(side, 11, match_seed + offset)
        if learner_side is not None:
            labeller.reset(learner_side, 11, match_seed)
        recorded = [side for side in (LEFT, RIGHT) if learner_side in (None, side)]
        open_rows = {(side, seat): ([], []) for side in recorded for seat in range(11)}

        def close(rows=open_rows):
            for (_, seat), (obs, acts) in rows.items():
                if obs:
                    sequences["goalie" if seat == 0 else "field"].append(
                        (np.array(obs, dtype=np.float32), np.array(acts, dtype=np.float64))
                    )
                    obs.clear()
                    acts.clear()

        while not game.match.over:
            commands = {}
            placing = game.match.mode in _PLACING
            if placing:
                close()
            for side, team in teams.items():
                views = game.views(side)
                commands[side] = _safe(team, views)
                if placing or side not in recorded:
                    continue
                labels = commands[side] if team is not learner else _safe(labeller, views)
                observations = observe_team(views, 11, 11, rules.normal_time, params)
                for view, observation, command in zip(views, observations, labels, strict=True):
                    if isinstance(command, Move | Exception):
                        continue
                    clean, _ = sanitize(command)
                    obs, acts = open_rows[(side, view.index)]
                    obs.append(observation)
                    acts.append(clean)
            game.step(commands[LEFT], commands[RIGHT])
        close()
    return sequences


def samples(data: Sequences) -> dict[str, int]:
    return {role: int(sum(len(obs) for obs, _ in data[role])) for role in ROLES}


def merge(first: Sequences, second: Sequences) -> Sequences:
    return {role: first[role] + second[role] for role in ROLES}


def train(
    data: Sequences,
    *,
    model: str = "mlp",
    shared: bool = False,
    epochs: int = 8,
    seed: int = 0,
    batch: int = 512,
    segment: int = 32,
    lr: float = 1e-3,
    normal_time: int | None = None,
) -> dict:
    """Fit the networks on ``record``'s sequences; returns the checkpoint's contents (``save`` writes it).
    An LSTM trains on segments of ``segment`` cycles (its state from zeros at each), ``batch // segment``
    segments a batch, so that a batch holds about as many cycles as an MLP's."""
    if model not in MODELS:
        raise ConfigError(f"unknown model {model!r}; models: {', '.join(MODELS)}")
    if not any(data[role] for role in ROLES):
        raise ConfigError("no demonstrations to train on")
    torch.manual_seed(seed)
    encoding = make_encoding("typed")
    groups = {"all": ROLES} if shared else {role: (role,) for role in ROLES}
    networks, losses = {}, {}
    input_size = next(obs.shape[1] for role in ROLES for obs, _ in data[role])
    for name, roles in groups.items():
        pieces = [(obs, encoding.encode(acts)) for role in roles for obs, acts in data[role]]
        if not pieces:
            raise ConfigError(f"no demonstrations for the {name} network")
        network = make_model(model, input_size, encoding.output_size)
        optimizer = torch.optim.Adam(network.parameters(), lr=lr)
        rng = np.random.default_rng(seed)
        if model == "mlp":
            inputs = torch.from_numpy(np.concatenate([obs for obs, _ in pieces]))
            targets = torch.from_numpy(np.concatenate([target for _, target in pieces]))
            count, size = len(inputs), batch
        else:
            segments = [
                (obs[a : a + segment], t[a : a + segment]) for obs, t in pieces for a in range(0, len(obs), segment)
            ]
            count, size = len(segments), max(1, batch // segment)
        for _ in range(epochs):
            order = rng.permutation(count)
            total, weight = 0.0, 0
            for start in range(0, count, size):
                chosen = order[start : start + size]
                if model == "mlp":
                    index = torch.from_numpy(chosen)
                    outputs, _ = network(inputs[index])
                    loss = encoding.loss(outputs, targets[index])
                    steps = len(chosen)
                else:
                    x, y, mask = _pad([segments[k] for k in chosen])
                    outputs, _ = network(x)
                    loss = encoding.loss(outputs, y, mask)
                    steps = int(mask.sum())
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
                total += float(loss.detach()) * steps
                weight += steps
            losses[name] = total / weight
        networks[name] = network.state_dict()
    return {
        "kind": KIND,
        "model": model,
        "shared": shared,
        "input_size": int(input_size),
        "encoding": "typed",
        "hidden": [100, 50],
        "networks": networks,
        "final_loss": losses,
        "samples": samples(data),
        "normal_time": int(normal_time if normal_time is not None else MatchRules().normal_time),
    }


def dagger(
    teacher: str = "formation",
    *,
    iterations: int = 2,
    matches: int = 2,
    half_time: int = 3000,
    seed: int = 0,
    data: Sequences | None = None,
    log=print,
    **train_args,
) -> dict:
    """Behaviour cloning on the teacher's own matches, then ``iterations`` rounds of DAgger: the
    learned team plays ``matches`` against the teacher, its states labelled by the teacher are added,
    and the networks are trained again on everything. ``data``: the first demonstrations, if recorded."""
    normal_time = 2 * half_time
    data = data if data is not None else record(teacher, matches, half_time, seed)
    checkpoint = train(data, normal_time=normal_time, **train_args)
    log(f"behaviour cloning: {checkpoint['samples']} samples, loss {checkpoint['final_loss']}")
    for iteration in range(1, iterations + 1):
        learner = LearnedTeam.from_checkpoint(checkpoint)
        visited = record(teacher, matches, half_time, trial_seed(seed, 1000 + iteration), learner=learner)
        data = merge(data, visited)
        checkpoint = train(data, normal_time=normal_time, **train_args)
        log(
            f"dagger {iteration}: +{samples(visited)} -> {checkpoint['samples']} samples, "
            f"loss {checkpoint['final_loss']}"
        )
    checkpoint["dagger_iterations"] = iterations
    return checkpoint


def save(checkpoint: dict, path: str | Path, **meta) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({**checkpoint, **meta}, path)
    return path


def load(path: str | Path) -> dict:
    path = Path(path)
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such team checkpoint") from None
    except Exception as error:
        raise ConfigError(f"{path}: not a team checkpoint ({type(error).__name__}: {error})") from None
    if not isinstance(checkpoint, dict) or checkpoint.get("kind") != KIND:
        raise ConfigError(f"{path}: not a learned team checkpoint (made by python -m agents.match_team)")
    return checkpoint


class LearnedTeam:
    """A team whose players act by a checkpoint of ``train`` (one network per role, or shared)."""

    def __init__(self, path: str | Path, name: str | None = None):
        self._build(load(path), str(path))
        self.name = name or Path(path).stem

    @classmethod
    def from_checkpoint(cls, checkpoint: dict, name: str = "learned") -> LearnedTeam:
        team = cls.__new__(cls)
        team._build(checkpoint, name)
        team.name = name
        return team

    def _build(self, checkpoint: dict, where: str) -> None:
        try:
            self.encoding = make_encoding(checkpoint["encoding"])
            self.model = checkpoint.get("model", "mlp")
            self.networks = {}
            for group, weights in checkpoint["networks"].items():
                network = make_model(
                    self.model, checkpoint["input_size"], self.encoding.output_size, checkpoint["hidden"]
                )
                network.load_state_dict(weights)
                network.eval()
                self.networks[group] = network
            self.shared = bool(checkpoint["shared"])
            if set(self.networks) != ({"all"} if self.shared else set(ROLES)):
                raise ValueError(f"networks {sorted(self.networks)} for shared={self.shared}")
            #: the match length the observations' "time left" was learned at
            self.normal_time = int(checkpoint.get("normal_time", MatchRules().normal_time))
            self.input_size = int(checkpoint["input_size"])
        except (KeyError, TypeError, ValueError, RuntimeError) as error:
            raise ConfigError(f"{where}: a broken team checkpoint ({type(error).__name__}: {error})") from None
        # eleven observations a cycle: more threads only contend (a 129-cycle match took 1.9 s on
        # this machine's default threads, 0.33 s on one)
        torch.set_num_threads(1)
        self.params = ServerParams()
        self.placer = FormationTeam()  # the kick-off places
        self.states: dict = {}

    def reset(self, side: int, players: int, seed: int) -> None:
        self.placer.reset(side, players, seed)
        self.states = {}

    def _run(self, group: str, observations: np.ndarray, seats: tuple) -> np.ndarray:
        network = self.networks[group]
        x = torch.from_numpy(observations.astype(np.float32))
        if self.model == "mlp":
            outputs, _ = network(x)
            return outputs.numpy()
        state = self.states.get((group, seats))  # the same players as last cycle: their state goes on
        outputs, self.states[(group, seats)] = network(x[:, None, :], state)
        return outputs[:, 0].numpy()

    def act(self, views: list[PlayerView]) -> list:
        if not views:
            return []
        if views[0].mode in _PLACING:
            self.states = {}  # a kick-off: every sequence begins again
            return self.placer.act(views)
        observations = observe_team(views, len(views), 11, self.normal_time, self.params)
        if observations.shape[1] != self.input_size:
            raise ValueError(
                f"the checkpoint takes {self.input_size} observation values, a view gives {observations.shape[1]}"
            )
        with torch.no_grad():
            if self.shared:
                outputs = self._run("all", observations, tuple(view.index for view in views))
            else:
                outputs = np.empty((len(views), self.encoding.output_size), dtype=np.float32)
                goalie = np.array([view.goalie for view in views])
                for role, rows in (("goalie", goalie), ("field", ~goalie)):
                    if rows.any():
                        seats = tuple(view.index for view, chosen in zip(views, rows, strict=True) if chosen)
                        outputs[rows] = self._run(role, observations[rows], seats)
        actions = self.encoding.decode(outputs)
        return [Action(int(kind), float(power), float(direction)) for kind, power, direction in actions]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.match_team", description=__doc__.split("\n")[0])
    parser.add_argument("--teacher", default="formation", choices=list(TEAMS))
    parser.add_argument("--model", default="mlp", choices=MODELS)
    parser.add_argument("--shared", action="store_true", help="one network for every player, the goalie too")
    parser.add_argument("--matches", type=int, default=2, help="matches recorded (and per DAgger round)")
    parser.add_argument("--half-time", type=int, default=3000)
    parser.add_argument("--epochs", type=int, default=8)
    parser.add_argument("--dagger", type=int, default=0, metavar="N", help="DAgger rounds after cloning (default 0)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    start = time.perf_counter()
    checkpoint = dagger(
        args.teacher,
        iterations=args.dagger,
        matches=args.matches,
        half_time=args.half_time,
        seed=args.seed,
        model=args.model,
        shared=args.shared,
        epochs=args.epochs,
    )
    meta = {"teacher": args.teacher, "matches": args.matches, "half_time": args.half_time}
    path = save(checkpoint, args.out, **meta)
    print(f"{path}: {checkpoint['samples']} samples, {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
