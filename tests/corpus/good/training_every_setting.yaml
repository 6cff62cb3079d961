rooms: [a, b, c]
doors: [[a, b], [b, c]]
dusty: [c]
training:
  alpha: 0.5
  gamma: 0.9
  episodes: 200
  max_steps: 50
  seed: 12345678901234567890
  epsilon: 0.3
  epsilon_decay: linear
  epsilon_min: 0.05
  alpha_decay: exponential
  alpha_min: 0.1
  until_converged: true
  tol: 0.001
  check_every: 20
