hand: builtin:parallel
object: builtin:mug
seed: 3
batch_size: 10
