format: jb-book
root: book/intro
parts:
  - caption: Getting started
    chapters:
      - file: notebooks/00_welcome
  - caption: Foundations
    chapters:
      - file: notebooks/01_many_agents
      - file: notebooks/02_torchrl_tensordict
      - file: notebooks/03_mingle_world
      - file: notebooks/04_ctde
  - caption: Reference
    chapters:
      - file: book/references
