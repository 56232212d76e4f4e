import numpy as np

from morphomove.batch.seeds import sampler, spawn_seeds


def test_seeds_are_the_spawned_children_of_the_root():
    seeds = spawn_seeds(3, 4)
    children = np.random.SeedSequence(3).spawn(4)
    assert seeds == [int(c.generate_state(1, np.uint32)[0]) for c in children]
    assert len(set(seeds)) == 4
    assert spawn_seeds(3, 4) == seeds  # the same root, the same seeds
    assert spawn_seeds(4, 4) != seeds
    assert spawn_seeds(3, 6)[:4] == seeds  # more trials do not change the first ones


def test_the_sampler_is_a_stream_apart_from_the_seeds():
    a, b = sampler(3).random(3), sampler(3).random(3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, sampler(4).random(3))
