# yaml-language-server: $schema=../schema/sweep.schema.json
# Which learning rate and exploration schedule work across the bundled apartments and two
# generated ones? 'dusty sweep sweeps/calibrate.yaml' runs 4 apartments x 4 combinations x 8 seeds.
apartments:
  - ../apartments/*.yaml
  - {generate: grid, width: 4, height: 4, seed: 3}
  - {generate: building, floors: 2, rooms_per_floor: 3, seed: 1}
settings:
  alpha: [0.5, 0.8]
  epsilon_decay: [none, linear]
  episodes: 2000
  until_converged: true
  tol: 0.001
seeds: 8
