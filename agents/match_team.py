"""Learned teams for full matches: MLP, LSTM and DAgger players cloned from a hand-coded team.

``record`` plays matches of a hand-coded team (``teachers.teams``) and keeps, for every player and
cycle in play, its observation (``sim.soccer_v0``'s 87-value vector of its own view) and the
teacher's command for it, as one sequence per player between two kick-offs. ``train`` fits
networks of ``agents.hfo.models`` (``mlp`` on single cycles, ``lstm`` on segments of ``segment``
cycles) with the typed action encoding (``agents.hfo.encoding``: the command's type, its power as
a class and an offset, its direction as sine and cosine). Players share networks by ``groups``:
``roles`` (the goalie's own network, one for the field players), ``positions`` (one network for
each of the eleven places) or ``all``. A network's input is the observation, the ball's and the
goal's directions off the player's body, and its seat as one-hot (``features``). ``dagger`` (Ross
et al. 2011, as the thesis uses it) lets the learned team play against the teacher, labels the
states its players reach with the teacher's command for the same view, adds them to the data and
trains again.

``LearnedTeam`` plays a checkpoint: each player decides from its own observation (an LSTM player
from its own history since the last kick-off). The ``move`` command before a kick-off and after a
goal is not learned (it is legal only there, and the recordings leave those cycles out): the
players take the formation's kick-off places, as the hand-coded teams do.

    python -m agents.match_team --out runs/teams/mlp_roles.pt [--model lstm] [--groups roles] [--dagger 2]

docs/MATCHES.md ("Learned teams") has the measured league.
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
from sim.soccer_v0 import (
    BALL_VALID,
    BALL_X,
    BALL_Y,
    BODY_COS,
    BODY_SIN,
    HALF,
    PITCH_SIZE,
    SELF_X,
    SELF_Y,
    observe_team,
)
from sim.trial import trial_seed
from teachers.teams import TEAMS, FormationTeam, make_team

KIND = "touchline-match-team"
ROLES = ("goalie", "field")
MODELS = ("mlp", "lstm")
SEATS = 11
#: the networks' hidden widths and epochs by default: the thesis's 100-50 over 8 epochs matched 79.9%
#: of the formation's command types on held-out cycles and 29.3% of its turns, 256-256 over 24 epochs
#: 86.1% and 65.1% (bench/match_team_fit.py; docs/MATCHES.md, "Learned teams")
HIDDEN, EPOCHS = (256, 256), 24
#: which seats share a network: one for all, the goalie's own and one for the field, or one a seat
GROUPS = {
    "all": {"all": tuple(range(SEATS))},
    "roles": {"goalie": (0,), "field": tuple(range(1, SEATS))},
    "positions": {str(seat): (seat,) for seat in range(SEATS)},
}
_PLACING = {PlayMode.BEFORE_KICK_OFF, PlayMode.AFTER_GOAL_L, PlayMode.AFTER_GOAL_R}

Sequences = dict[int, list[tuple[np.ndarray, np.ndarray]]]  #: seat -> [(observations (T, 87), commands (T, 3))]


EXTRA = SEATS + 5  #: what ``features`` adds to an observation


def features(observations: np.ndarray, seats) -> np.ndarray:
    """A network's input: each observation, then the ball's and the opponents' goal's directions
    from the body (sine and cosine of the angle off the body's heading: what a player turns by, which
    a small network hardly computes from the world-frame vectors), the goal's distance, and the
    player's seat as one-hot (its place in the formation)."""
    obs = observations.astype(np.float32)
    count = len(obs)
    body_sin, body_cos = obs[:, BODY_SIN], obs[:, BODY_COS]

    def off_body(dx, dy):
        norm = np.hypot(dx, dy)
        norm = np.where(norm > 1e-9, norm, 1.0)
        ux, uy = dx / norm, dy / norm
        return uy * body_cos - ux * body_sin, ux * body_cos + uy * body_sin

    ball_sin, ball_cos = off_body(obs[:, BALL_X] * PITCH_SIZE[0], obs[:, BALL_Y] * PITCH_SIZE[1])
    seen = obs[:, BALL_VALID]
    goal_dx = (1.0 - obs[:, SELF_X]) * HALF[0]
    goal_dy = -obs[:, SELF_Y] * HALF[1]
    goal_sin, goal_cos = off_body(goal_dx, goal_dy)
    extra = np.zeros((count, EXTRA), dtype=np.float32)
    extra[:, 0], extra[:, 1] = ball_sin * seen, ball_cos * seen
    extra[:, 2], extra[:, 3] = goal_sin, goal_cos
    extra[:, 4] = np.hypot(goal_dx, goal_dy) / PITCH_SIZE[0]
    extra[np.arange(count), 5 + np.asarray(seats)] = 1.0
    return np.concatenate([obs, extra], axis=1)


def record(
    teacher: str = "formation",
    matches: int = 2,
    half_time: int = 3000,
    seed: int = 0,
    learner: LearnedTeam | None = None,
    opponents: tuple[str, ...] = (),
) -> Sequences:
    """Each player's sequences of (observation, teacher's command) over ``matches`` matches.

    The teacher plays match k on the left when k is even, on the right when odd. Its opponent is
    ``opponents[k % len(opponents)]`` (default: the teacher itself, both sides recorded then), and
    only the teacher's side is recorded. With ``learner`` the learner is the opponent and only its
    players' states are recorded, labelled with what the teacher would command in the same view
    (DAgger).
    """
    for name in (teacher, *opponents):
        if name not in TEAMS:
            raise ConfigError(f"unknown team {name!r}; teams: {', '.join(TEAMS)}")
    params = ServerParams()
    rules = MatchRules(half_time=half_time, nr_extra_halfs=0)
    sequences: Sequences = {seat: [] for seat in range(SEATS)}
    for k in range(matches):
        match_seed = trial_seed(seed, k)
        game = MatchGame(rules=rules, seed=match_seed)
        side = LEFT if k % 2 == 0 else RIGHT
        other = opponents[k % len(opponents)] if opponents else teacher
        teams = {side: make_team(teacher), -side: learner if learner is not None else make_team(other)}
        for offset, each in enumerate((LEFT, RIGHT)):
            teams[each].reset(each, 11, match_seed + offset)
        if learner is not None:  # DAgger: the teacher labels the learner's views
            recorded, learner_side = [-side], -side
            labeller = make_team(teacher)
            labeller.reset(-side, 11, match_seed)
        else:
            recorded, learner_side = ([LEFT, RIGHT] if other == teacher else [side]), None
        open_rows = {(side, seat): ([], []) for side in recorded for seat in range(11)}

        def close(rows=open_rows):
            for (_, seat), (obs, acts) in rows.items():
                if obs:
                    sequences[seat].append((np.array(obs, dtype=np.float32), np.array(acts, dtype=np.float64)))
                    obs.clear()
                    acts.clear()

        while not game.match.over:
            commands = {}
            placing = game.match.mode in _PLACING
            if placing:
                close()
            for each, team in teams.items():
                views = game.views(each)
                commands[each] = _safe(team, views)
                if placing or each not in recorded:
                    continue
                labels = commands[each] if each != learner_side else _safe(labeller, views)
                observations = observe_team(views, 11, 11, rules.normal_time, params)
                for view, observation, command in zip(views, observations, labels, strict=True):
                    if isinstance(command, Move | Exception):
                        continue
                    clean, _ = sanitize(command)
                    obs, acts = open_rows[(each, view.index)]
                    obs.append(observation)
                    acts.append(clean)
            game.step(commands[LEFT], commands[RIGHT])
        close()
    return sequences


def samples(data: Sequences) -> dict[str, int]:
    """Recorded cycles per role (the goalie's, the field players')."""
    count = {seat: int(sum(len(obs) for obs, _ in data[seat])) for seat in range(SEATS)}
    return {"goalie": count[0], "field": sum(count.values()) - count[0]}


def merge(first: Sequences, second: Sequences) -> Sequences:
    return {seat: first[seat] + second[seat] for seat in range(SEATS)}


def train(
    data: Sequences,
    *,
    model: str = "mlp",
    groups: str = "roles",
    epochs: int = EPOCHS,
    seed: int = 0,
    batch: int = 512,
    segment: int = 32,
    lr: float = 1e-3,
    normal_time: int | None = None,
    threads: int = 1,
    hidden: tuple[int, ...] = HIDDEN,
) -> dict:
    """Fit the networks on ``record``'s sequences; returns the checkpoint's contents (``save`` writes it).
    An LSTM trains on segments of ``segment`` cycles (its state from zeros at each), ``batch // segment``
    segments a batch, so that a batch holds about as many cycles as an MLP's."""
    if model not in MODELS:
        raise ConfigError(f"unknown model {model!r}; models: {', '.join(MODELS)}")
    if groups not in GROUPS:
        raise ConfigError(f"unknown groups {groups!r}; groups: {', '.join(GROUPS)}")
    if not any(data.get(seat) for seat in range(SEATS)):
        raise ConfigError("no demonstrations to train on")
    torch.set_num_threads(max(1, threads))  # batches of 512 cycles: more threads mostly contend
    torch.manual_seed(seed)
    encoding = make_encoding("typed")
    networks, losses = {}, {}
    input_size = next(obs.shape[1] for seat in range(SEATS) for obs, _ in data[seat])
    for name, seats in GROUPS[groups].items():
        pieces = [
            (features(obs, [seat] * len(obs)), encoding.encode(acts)) for seat in seats for obs, acts in data[seat]
        ]
        if not pieces:
            raise ConfigError(f"no demonstrations for the {name} network")
        network = make_model(model, input_size + EXTRA, encoding.output_size, tuple(hidden))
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
        "groups": groups,
        "input_size": int(input_size),
        "encoding": "typed",
        "hidden": list(hidden),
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
    opponents: tuple[str, ...] = (),
    log=print,
    **train_args,
) -> dict:
    """Behaviour cloning on the teacher's own matches, then ``iterations`` rounds of DAgger: the
    learned team plays ``matches`` against the teacher, its states labelled by the teacher are added,
    and the networks are trained again on everything. ``data``: the first demonstrations, if recorded
    (else ``record``'s, against ``opponents``)."""
    normal_time = 2 * half_time
    data = data if data is not None else record(teacher, matches, half_time, seed, opponents=opponents)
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
    """A team whose players act by a checkpoint of ``train``: each player by its group's network."""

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
                    self.model, checkpoint["input_size"] + EXTRA, self.encoding.output_size, checkpoint["hidden"]
                )
                network.load_state_dict(weights)
                network.eval()
                self.networks[group] = network
            self.groups = checkpoint["groups"]
            if self.groups not in GROUPS or set(self.networks) != set(GROUPS[self.groups]):
                raise ValueError(f"networks {sorted(self.networks)} for groups {self.groups!r}")
            #: seat -> its network's name
            self.group_of = {seat: name for name, seats in GROUPS[self.groups].items() for seat in seats}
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
        x = torch.from_numpy(features(observations, seats))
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
        outputs = np.empty((len(views), self.encoding.output_size), dtype=np.float32)
        chosen: dict[str, list[int]] = {}
        for row, view in enumerate(views):
            chosen.setdefault(self.group_of[min(view.index, SEATS - 1)], []).append(row)
        with torch.no_grad():
            for group, rows in chosen.items():
                seats = tuple(min(views[row].index, SEATS - 1) for row in rows)
                outputs[rows] = self._run(group, observations[rows], seats)
        actions = self.encoding.decode(outputs)
        return [Action(int(kind), float(power), float(direction)) for kind, power, direction in actions]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.match_team", description=__doc__.split("\n")[0])
    parser.add_argument("--teacher", default="formation", choices=list(TEAMS))
    parser.add_argument("--model", default="mlp", choices=MODELS)
    parser.add_argument(
        "--groups",
        default="roles",
        choices=list(GROUPS),
        help="which players share a network: roles (the goalie's own, one for the field; default), "
        "positions (one a seat) or all",
    )
    parser.add_argument("--matches", type=int, default=2, help="matches recorded (and per DAgger round)")
    parser.add_argument(
        "--opponents",
        default="",
        help="the teacher's opponents in the recorded matches, in turn, comma-separated (default: itself)",
    )
    parser.add_argument("--half-time", type=int, default=3000)
    parser.add_argument("--epochs", type=int, default=EPOCHS)
    parser.add_argument(
        "--hidden",
        default=",".join(map(str, HIDDEN)),
        help="the hidden layers' widths (default %(default)s: the thesis's 100,50 turns too seldom here)",
    )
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
        groups=args.groups,
        epochs=args.epochs,
        hidden=tuple(int(width) for width in args.hidden.split(",")),
        opponents=tuple(name for name in args.opponents.split(",") if name),
    )
    meta = {"teacher": args.teacher, "matches": args.matches, "half_time": args.half_time, "opponents": args.opponents}
    path = save(checkpoint, args.out, **meta)
    print(f"{path}: {checkpoint['samples']} samples, {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
