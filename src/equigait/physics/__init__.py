"""Physics: HorseSpec -> MuJoCo model, batched rollouts, gait metrics."""
