# No curriculum: train on the configured world from the first frame.
name: none
stages: []
