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
      - file: notebooks/04_mappo_from_parts
      - file: notebooks/05_ctde
  - caption: Shaping and curricula
    chapters:
      - file: notebooks/06_reward_shaping
      - file: notebooks/07_curriculum
  - caption: Judging and deploying
    chapters:
      - file: notebooks/08_judging_a_team
      - file: notebooks/09_robust_perception
  - caption: Your project
    chapters:
      - file: notebooks/10_capstone
      - file: notebooks/11_beyond
  - caption: Reference
    chapters:
      - file: book/instructors
      - file: book/kit
      - file: book/results
      - file: book/glossary
      - file: book/reference
      - file: book/references
