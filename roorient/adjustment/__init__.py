"""The one adjustment pipeline: prepare and check a stack of models, solve it, snoop or
reweight it, and stream many models through it in stacks."""
