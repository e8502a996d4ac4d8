"""Checkpoints that load without running code: ``torch.save`` of a dict that holds only a JSON
header (a string), the model's state dict and optional training state, read back with
``torch.load(weights_only=True)`` (which refuses pickled objects).

Header (``touchline-hfo-policy``, version 1): ``model`` (``mlp`` or ``lstm``), ``hidden``,
``input_size``, ``output_size``, ``encoding``, ``features`` (set, size, teammates, opponents,
team), ``train`` (the training config), ``metrics`` and ``versions``. ``weights`` holds the best
weights (by validation loss); ``training`` (optional) holds what ``resume`` needs: epoch, the current
weights, optimiser state, best loss, epochs without improvement, history.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import torch

from agents.hfo.encoding import ENCODINGS, make_encoding
from agents.hfo.models import MODELS, make_model
from sim.params import ConfigError

FORMAT = "touchline-hfo-policy"
VERSION = 1
REQUIRED = ("model", "hidden", "input_size", "output_size", "encoding", "features")


class CheckpointError(ConfigError):
    """A checkpoint that cannot be used; the message names the file and the mismatch."""


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    try:
        touchline = version("touchline")
    except PackageNotFoundError:
        touchline = "unknown"
    return {"touchline": touchline, "torch": torch.__version__, "numpy": np.__version__}


def save(path, header: dict, weights: dict, training: dict | None = None) -> Path:
    """Write a checkpoint atomically (a crash mid-write leaves the old file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = {**header, "format": FORMAT, "version": VERSION, "versions": versions()}
    payload = {"header": json.dumps(header), "weights": weights}
    if training is not None:
        payload["training"] = training
    temporary = path.with_name(path.name + ".tmp")
    torch.save(payload, temporary)
    temporary.replace(path)
    return path


def read(path) -> dict:
    """The raw payload, with ``header`` parsed and checked; raises ``CheckpointError``."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except (
        RuntimeError,
        EOFError,
        OSError,
        zipfile.BadZipFile,
        io.UnsupportedOperation,
        ValueError,
    ) as error:
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise CheckpointError(f"{path}: not a readable checkpoint ({first_line})") from error
    except Exception as error:  # weights_only refusing a pickled object raises UnpicklingError
        raise CheckpointError(
            f"{path}: refused to load ({type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''})"
        ) from error
    if not isinstance(payload, dict) or "header" not in payload or "weights" not in payload:
        raise CheckpointError(f"{path}: not a {FORMAT} checkpoint (no header and weights)")
    try:
        header = json.loads(payload["header"])
    except (TypeError, json.JSONDecodeError) as error:
        raise CheckpointError(f"{path}: the header is not valid JSON ({error})") from error
    if header.get("format") != FORMAT:
        raise CheckpointError(f"{path}: format {header.get('format')!r}, expected {FORMAT!r}")
    if header.get("version") != VERSION:
        raise CheckpointError(f"{path}: checkpoint version {header.get('version')!r}, this reader knows {VERSION}")
    missing = [key for key in REQUIRED if key not in header]
    if missing:
        raise CheckpointError(f"{path}: the header lacks {', '.join(missing)}")
    if header["model"] not in MODELS:
        raise CheckpointError(f"{path}: unknown model {header['model']!r} (known: {', '.join(MODELS)})")
    if header["encoding"] not in ENCODINGS:
        raise CheckpointError(f"{path}: unknown action encoding {header['encoding']!r} (known: {', '.join(ENCODINGS)})")
    payload["header"] = header
    return payload


def build(header: dict, weights: dict, path="checkpoint"):
    """The model of ``header`` with ``weights`` loaded; shape or key mismatches raise
    ``CheckpointError`` naming the tensors."""
    encoding = make_encoding(header["encoding"])
    if header["output_size"] != encoding.output_size:
        raise CheckpointError(
            f"{path}: output size {header['output_size']} does not match the "
            f"{header['encoding']!r} encoding's {encoding.output_size}"
        )
    model = make_model(header["model"], int(header["input_size"]), int(header["output_size"]), header["hidden"])
    expected = model.state_dict()
    missing = sorted(set(expected) - set(weights))
    unexpected = sorted(set(weights) - set(expected))
    wrong = [
        f"{key} {tuple(weights[key].shape)} != {tuple(expected[key].shape)}"
        for key in expected
        if key in weights and tuple(weights[key].shape) != tuple(expected[key].shape)
    ]
    if missing or unexpected or wrong:
        parts = []
        if missing:
            parts.append(f"missing tensors {', '.join(missing[:4])}")
        if unexpected:
            parts.append(f"unexpected tensors {', '.join(unexpected[:4])}")
        if wrong:
            parts.append(f"shape mismatch {'; '.join(wrong[:4])}")
        raise CheckpointError(
            f"{path}: weights do not fit a {header['model']} {header['input_size']}-"
            f"{'-'.join(map(str, header['hidden']))}-{header['output_size']}: " + "; ".join(parts)
        )
    model.load_state_dict(weights)
    model.eval()
    return model, encoding


def load(path):
    """``(model, encoding, header)`` from a checkpoint file."""
    payload = read(path)
    model, encoding = build(payload["header"], payload["weights"], path)
    return model, encoding, payload["header"]
