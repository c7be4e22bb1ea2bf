# The project's own collision-regression suite (issue 42), run by `auvlab regress` in CI
# (Regression.ShippedScenesSuite): every shipped scene's greedy episode, step by step as recorded, and
# the fallback supervisor's zero-collision cases. The record is shipped.record/; after a deliberate change
# to geometry, dynamics, sensing or an agent, rerecord it and review the diff:
#   build/bin/auvlab regress tests/regression/suites/shipped.yaml --record tests/regression/suites/shipped.record
name: shipped-scenes
cases:
  - name: default-greedy
    scene: ../../../scenes/default.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: tracking_9d-greedy
    scene: ../../../scenes/tracking_9d.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: tracking_18d-greedy
    scene: ../../../scenes/tracking_18d.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: tracking_27d-greedy
    scene: ../../../scenes/tracking_27d.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: tracking_36d-greedy
    scene: ../../../scenes/tracking_36d.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: tracking_dense-greedy
    scene: ../../../scenes/tracking_dense.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  - name: small_open-greedy
    scene: ../../../scenes/small_open.yaml
    set: {episode.max_steps: 120}
    agent: {name: greedy}
    seed: 1
    episodes: 1
    expect: {same_as_record: true}
  # Greedy pursuit alone collides in the first of these episodes (seed 4, 300 steps); under the
  # supervisor it must not.
  - name: dense-greedy-supervised
    scene: ../../../scenes/tracking_dense.yaml
    set: {episode.max_steps: 300}
    agent: {name: greedy}
    supervisor: rrtconnect
    seed: 4
    episodes: 3
    expect: {max_collisions: 0, max_out_of_bounds: 0, same_as_record: true}
