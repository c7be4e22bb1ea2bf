# Collision-regression suite of the potential_field plugin (docs/regression-tests.md). Its record is
# record/, made with `auvlab --plugin build/libauvlab_plugin_potential_field.so regress suite.yaml
# --record record`; `ctest` in the example's build checks each case against it.
name: potential_field
cases:
  # Greedy pursuit collides with the pillars on these episodes; the plugin must not, must keep its
  # clearance, and must drive the recorded trajectories.
  - name: pillars
    scene: pillars.yaml
    agent: {name: potential_field}
    seed: 1
    episodes: 4
    expect: {max_collisions: 0, max_out_of_bounds: 0, min_clearance_m: 0.3, min_success_rate: 0.75,
             same_as_record: true}
  # A wider net on the same scene: the collision rate may not rise over the record's, paired on the
  # same episodes (McNemar, exact).
  - name: pillars-many
    scene: pillars.yaml
    set: {episode.max_steps: 200}
    agent: {name: potential_field, params: {}}
    seed: 2
    episodes: 12
    expect: {max_collision_increase: 0.0}
