import numpy as np
import pytest
import torch

from smca.learning.replay import ReplayMemory


def fill(memory: ReplayMemory, n: int) -> None:
    for i in range(n):
        state = np.full(memory.state_shape, i, np.float32)
        memory.add(state, i % 3, float(i), state + 0.5, done=i % 2 == 0)


def test_capacity_is_respected_and_the_oldest_is_overwritten():
    memory = ReplayMemory(5, (2,))
    fill(memory, 3)
    assert len(memory) == 3
    fill(memory, 8)  # rewards 0..7 again: 0..7 total 11 adds
    assert len(memory) == 5 and memory.added == 11
    # slots 0..2 took rewards 0,1,2, then 0..7 went to slots 3,4,0,1,2,3,4,0: the newest five
    assert memory.state_dict()["rewards"].tolist() == [7.0, 3.0, 4.0, 5.0, 6.0]


def test_state_dict_round_trips_and_resumes_sampling():
    memory = ReplayMemory(4, (1, 2, 2))
    fill(memory, 6)
    state = memory.state_dict()
    assert state["rewards"].tolist() == [4.0, 5.0, 2.0, 3.0] and state["next"] == 2
    copy = ReplayMemory(4, (1, 2, 2))
    copy.load_state_dict(state)
    rng_a, rng_b = np.random.default_rng(3), np.random.default_rng(3)
    for a, b in zip(memory.sample(16, rng_a), copy.sample(16, rng_b), strict=True):
        assert torch.equal(a, b)
    fill(memory, 1)
    fill(copy, 1)  # both overwrite the same slot next
    assert torch.equal(memory.state_dict()["states"], copy.state_dict()["states"])
    with pytest.raises(ValueError):
        ReplayMemory(4, (3,)).load_state_dict(state)
    with pytest.raises(ValueError):
        ReplayMemory(3, (1, 2, 2)).load_state_dict(state)


def test_sample_shapes_dtypes_and_generator():
    memory = ReplayMemory(10, (1, 3, 3))
    fill(memory, 7)
    batch = memory.sample(4, np.random.default_rng(0))
    assert batch.states.shape == batch.next_states.shape == (4, 1, 3, 3)
    assert batch.actions.dtype == torch.int64 and batch.rewards.dtype == torch.float32
    assert batch.dones.shape == (4,)
    assert set(batch.rewards.tolist()) <= set(range(7))
    # the transition stays together: next_state = state + 0.5, done = even reward
    assert torch.equal(batch.next_states, batch.states + 0.5)
    assert torch.equal(batch.dones, (batch.rewards % 2 == 0).float())
    again = memory.sample(4, np.random.default_rng(0))
    assert torch.equal(batch.states, again.states)


def test_nbytes_counts_every_preallocated_column():
    memory = ReplayMemory(100, (1, 6, 6))
    assert memory.nbytes == 100 * (2 * 36 * 4 + 8 + 4 + 4)


def test_empty_and_bad_capacity():
    with pytest.raises(ValueError):
        ReplayMemory(3, (2,)).sample(1, np.random.default_rng(0))
    with pytest.raises(ValueError):
        ReplayMemory(0, (2,))
