# ablations
