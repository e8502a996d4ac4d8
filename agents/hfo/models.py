"""The thesis's networks: an MLP 100-50-out (ReLU) and a stacked LSTM 100-50-out (tanh cells,
linear output). Both map (..., features) to (..., outputs); the LSTM also takes and returns its
hidden state so that a player can carry it through a trial."""

from __future__ import annotations

import torch
from torch import nn

State = list[tuple[torch.Tensor, torch.Tensor]]


class MLP(nn.Module):
    recurrent = False

    def __init__(self, input_size: int, output_size: int, hidden: tuple[int, ...] = (100, 50)):
        super().__init__()
        layers, width = [], input_size
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        layers.append(nn.Linear(width, output_size))
        self.net = nn.Sequential(*layers)
        self.input_size, self.output_size, self.hidden = input_size, output_size, tuple(hidden)

    def forward(self, x: torch.Tensor, state: State | None = None) -> tuple[torch.Tensor, None]:
        return self.net(x), None


class StackedLSTM(nn.Module):
    """LSTM layers of the given widths, one after the other, then a linear read-out at every step."""

    recurrent = True

    def __init__(self, input_size: int, output_size: int, hidden: tuple[int, ...] = (100, 50)):
        super().__init__()
        widths = [input_size, *hidden]
        self.layers = nn.ModuleList(nn.LSTM(widths[k], widths[k + 1], batch_first=True) for k in range(len(hidden)))
        self.readout = nn.Linear(widths[-1], output_size)
        self.input_size, self.output_size, self.hidden = input_size, output_size, tuple(hidden)

    def initial_state(self, batch: int) -> State:
        return [(torch.zeros(1, batch, size), torch.zeros(1, batch, size)) for size in self.hidden]

    def forward(self, x: torch.Tensor, state: State | None = None) -> tuple[torch.Tensor, State]:
        """``x`` is (batch, time, features); ``state`` (or zeros) is the state before the first step."""
        state = state if state is not None else self.initial_state(x.shape[0])
        new_state = []
        for layer, layer_state in zip(self.layers, state, strict=True):
            x, layer_state = layer(x, layer_state)
            new_state.append(layer_state)
        return self.readout(x), new_state


MODELS = {"mlp": MLP, "lstm": StackedLSTM}


def make_model(kind: str, input_size: int, output_size: int, hidden=(100, 50)) -> nn.Module:
    if kind not in MODELS:
        raise ValueError(f"unknown model {kind!r}; choose from {', '.join(MODELS)}")
    return MODELS[kind](input_size, output_size, tuple(hidden))
