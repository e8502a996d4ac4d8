"""Imitation learning for HFO: demonstrations, action encodings, MLP and LSTM models, training,
DAgger, checkpoints, learned policies, batched rollouts, evaluation and the thesis's experiment."""
