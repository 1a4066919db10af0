# privflock_coordinator: discriminator (CNN, trainer), GA, evaluators, run loop.
