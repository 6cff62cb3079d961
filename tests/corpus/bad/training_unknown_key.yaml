# expect: training_unknown_key.yaml:7:3: unknown key 'sed' in 'training'; did you mean 'seed'? (the keys are 'alpha', 'gamma', 'episodes', 'max_steps', 'seed', 'epsilon', 'epsilon_decay', 'epsilon_min', 'alpha_decay', 'alpha_min', 'until_converged', 'tol', 'check_every', 'learner')
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  sed: 3
