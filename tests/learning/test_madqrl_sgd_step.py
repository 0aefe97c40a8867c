"""DirectSGDStep gives the bits of ``optimizer.step()`` and keeps the optimiser's state."""

import pytest
import torch

from smca.learning.madqrl.sgd_step import DirectSGDStep


def _params(seed: int = 0) -> list[torch.nn.Parameter]:
    gen = torch.Generator().manual_seed(seed)
    return [torch.nn.Parameter(torch.randn(shape, generator=gen)) for shape in [(4, 3), (3,)]]


def _grads(step: int, params) -> list[torch.Tensor]:
    gen = torch.Generator().manual_seed(100 + step)
    return [torch.randn(p.shape, generator=gen) for p in params]


def _run(kwargs: dict, direct: bool, steps: int = 5, lr_after: float | None = None):
    params = _params()
    optimizer = torch.optim.SGD(params, fused=True, **kwargs)
    grads = [torch.zeros_like(p) for p in params]
    stepper = DirectSGDStep(params, grads)
    for k in range(steps):
        for g, new in zip(grads, _grads(k, params), strict=True):
            g.copy_(new)
        if lr_after is not None and k == 2:
            optimizer.param_groups[0]["lr"] = lr_after
        if direct:
            with torch.no_grad():
                stepper.step(optimizer)
        else:
            for p, g in zip(params, grads, strict=True):
                p.grad = g
            optimizer.step()
    if direct:  # the kernel was called directly: step() never saw the gradients
        assert all(p.grad is None for p in params)
    return params, optimizer


CASES = {
    "momentum": dict(lr=0.01, momentum=0.9, weight_decay=5e-7),
    "plain": dict(lr=0.1),
    "nesterov": dict(lr=0.05, momentum=0.5, nesterov=True, weight_decay=1e-3),
    "dampening": dict(lr=0.05, momentum=0.7, dampening=0.3, maximize=True),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_direct_step_gives_the_bits_of_step(case):
    for lr_after in (None, 0.003):
        ours, ours_opt = _run(CASES[case], direct=True, lr_after=lr_after)
        theirs, their_opt = _run(CASES[case], direct=False, lr_after=lr_after)
        for a, b in zip(ours, theirs, strict=True):
            assert torch.equal(a, b)
        ours_state, their_state = ours_opt.state_dict(), their_opt.state_dict()
        assert ours_state["param_groups"] == their_state["param_groups"]
        assert ours_state["state"].keys() == their_state["state"].keys()
        for k, entry in their_state["state"].items():
            assert torch.equal(ours_state["state"][k]["momentum_buffer"], entry["momentum_buffer"])


def test_a_reloaded_optimiser_steps_from_its_loaded_buffers():
    reference, reference_opt = _run(CASES["momentum"], direct=False, steps=6)
    params, optimizer = _run(CASES["momentum"], direct=True, steps=3)
    saved = optimizer.state_dict()
    # the buffers are replaced by those of the checkpoint (the same values, new tensors)
    optimizer.load_state_dict(saved)
    grads = [torch.zeros_like(p) for p in params]
    stepper = DirectSGDStep(params, grads)
    for k in range(3, 6):
        for g, new in zip(grads, _grads(k, params), strict=True):
            g.copy_(new)
        with torch.no_grad():
            stepper.step(optimizer)
    for a, b in zip(params, reference, strict=True):
        assert torch.equal(a, b)


def test_hooks_and_other_optimisers_go_through_step():
    params = _params()
    grads = _grads(0, params)
    calls = []
    optimizer = torch.optim.SGD(params, lr=0.1, fused=True)
    handle = optimizer.register_step_post_hook(lambda *args: calls.append(1))
    stepper = DirectSGDStep(params, grads)
    with torch.no_grad():
        stepper.step(optimizer)
    assert calls == [1]
    handle.remove()
    with torch.no_grad():
        stepper.step(optimizer)
    assert calls == [1]
    adam = torch.optim.Adam(params, lr=0.1)
    before = [p.detach().clone() for p in params]
    with torch.no_grad():
        stepper.step(adam)
    assert all(not torch.equal(a, b) for a, b in zip(params, before, strict=True))
    assert len(adam.state) == 2  # Adam's own step ran


def test_a_torch_without_the_fused_kernel_steps_through_step(monkeypatch):
    from smca.learning.madqrl import sgd_step

    monkeypatch.setattr(sgd_step, "_FUSED_SGD", None)
    ours, _ = _run(CASES["momentum"], direct=False)
    params = _params()
    optimizer = torch.optim.SGD(params, fused=True, **CASES["momentum"])
    grads = [torch.zeros_like(p) for p in params]
    stepper = DirectSGDStep(params, grads)
    for k in range(5):
        for g, new in zip(grads, _grads(k, params), strict=True):
            g.copy_(new)
        with torch.no_grad():
            stepper.step(optimizer)
    assert all(p.grad is not None for p in params)  # step() ran, with the gradients attached
    for a, b in zip(params, ours, strict=True):
        assert torch.equal(a, b)
