# The course plan on the instructors' page, as data: tools/course_plan.py renders it (and the
# time per chapter) into book/instructors.md, and tests/test_course_plan.py checks that every
# lab's two hours cover the exercises it assigns, each exercise's time as its chapter states it.
# lab / homework: exercise labels, or "chN" for every exercise of chapter N.
lab_minutes: 120
weeks:
  - lecture: "chapters 0 and 1: why many agents are different"
    lab: [ch0, ch1]
  - lecture: "chapter 2: TorchRL and TensorDict"
    lab: [ch2]
  - lecture: "chapter 3: the Mingle world"
    lab: [ch3]
  - lecture: "chapter 4: MAPPO from parts"
    lab: [ch4-ex1, ch4-ex2, ch4-policy, ch4-ex3, ch4-critic, ch4-ex4, ch4-ex5, ch4-ex6, ch4-loss, ch4-buffer,
          ch4-collector, ch4-learn]
    homework_exercises: [ch4-value-loss, ch4-entropy, ch4-ex7, ch4-ex8, ch4-ex9]
  - lecture: "chapter 5: centralised training, decentralised execution"
    lab: [ch5]
    homework: "one longer run per student, different seeds, pooled next week"
  - lecture: "chapter 6: reward shaping"
    lab: [ch6-ex1, ch6-ex2, ch6-ex3, ch6-ex4, ch6-ex5]
    homework_exercises: [ch6-ex6, ch6-ex7]
  - lecture: "chapter 7: curriculum learning"
    lab: [ch7-ex1, ch7-ex2, ch7-ex3, ch7-ex4]
    homework_exercises: [ch7-ex5]
  - lecture: "chapter 8: judging a team"
    lab: [ch8]
  - lecture: "chapter 9: robust perception and safety"
    lab: [ch9]
    homework: "project proposal (chapter 10's brief)"
  - lecture: "chapter 10: the capstone; chapter 11: beyond (reading)"
    lab: [ch10]
    homework: "first project runs; chapter 11's exercises for those who want them"
  - lecture: "(project) progress talks, five minutes each"
    lab: []
    homework: "all seeds of both arms"
  - lecture: "(project) presentations"
    lab: []
    homework: "report due"
