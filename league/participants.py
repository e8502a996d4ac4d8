"""Participants in a worker: a seat's policy built from its participant description, and the
failure a participant that cannot play raises.

A participant description is ``league.tournament.Participant`` as a dict (units carry them to
worker processes): ``kind`` is "builtin", "checkpoint", "learned" or "remote"; a remote participant
has no local policy (``league.remote`` serves its seats)."""

from __future__ import annotations


class AgentFailure(Exception):
    """A participant could not play: ``status`` is TIMEOUT, ERROR or INVALID."""

    def __init__(self, participant: str, status: str, detail: str):
        super().__init__(f"{participant}: {status}: {detail}")
        self.participant, self.status, self.detail = participant, status, detail


def build_policy(participant: dict):
    """A local policy for one seat from a participant description (``Participant`` as a dict)."""
    kind, source, name = participant["kind"], participant["source"], participant["name"]
    try:
        if kind in ("builtin", "checkpoint"):
            from agents.policies import resolve_policy

            if kind == "checkpoint":
                import torch

                torch.set_num_threads(1)  # one worker process per core: more threads only contend
            return resolve_policy(source, name=name if kind == "checkpoint" else None)
        if kind == "learned":
            from league.learned import learned_policy

            return learned_policy(source, checkpoint=participant.get("checkpoint"))
    except AgentFailure:
        raise
    except Exception as error:  # a broken checkpoint or class is this participant's failure, not ours
        raise AgentFailure(name, "ERROR", f"cannot load {kind} {source!r}: {type(error).__name__}: {error}") from error
    raise AgentFailure(name, "ERROR", f"{kind} participants cannot sit in a local seat")


def is_remote(participant: dict) -> bool:
    return participant["kind"] == "remote"


__all__ = ["AgentFailure", "build_policy", "is_remote"]
