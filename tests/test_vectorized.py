"""The stacked ensemble layers equal K separate nn.Linear layers, forward and backward."""

import pytest
import torch as th
from torch import nn

from sb3_hrl2e.common.vectorized import VectorizedLinear, VectorizedMLP


def separate_linears(layer: VectorizedLinear) -> list[nn.Linear]:
    """K nn.Linear layers holding copies of the stacked weights."""
    linears = []
    for k in range(layer.n_members):
        linear = nn.Linear(layer.in_features, layer.out_features)
        with th.no_grad():
            linear.weight.copy_(layer.weight[k].T)
            linear.bias.copy_(layer.bias[k, 0])
        linears.append(linear)
    return linears


@pytest.mark.parametrize("shared", [False, True])
def test_vectorized_linear_matches_separate_layers(shared):
    th.manual_seed(0)
    k, batch, d_in, d_out = 4, 7, 5, 3
    layer = VectorizedLinear(d_in, d_out, k)
    linears = separate_linears(layer)
    x = th.randn(batch, d_in) if shared else th.randn(k, batch, d_in)
    out = layer(x)
    assert out.shape == (k, batch, d_out)
    reference = th.stack([lin(x if shared else x[i]) for i, lin in enumerate(linears)])
    th.testing.assert_close(out, reference)

    # Gradients: the same scalar loss through both gives the same per-member gradients.
    weights = th.randn(k, batch, d_out)
    (out * weights).sum().backward()
    (reference * weights).sum().backward()
    for i, lin in enumerate(linears):
        th.testing.assert_close(layer.weight.grad[i], lin.weight.grad.T)
        th.testing.assert_close(layer.bias.grad[i, 0], lin.bias.grad)


def test_member_slice_uses_only_those_members():
    th.manual_seed(1)
    mlp = VectorizedMLP(6, 2, 5, net_arch=(8, 8))
    x = th.randn(3, 10, 6)
    full = mlp(th.cat([th.zeros(1, 10, 6), x, th.zeros(1, 10, 6)]))
    th.testing.assert_close(mlp(x, members=slice(1, 4)), full[1:4])


def test_initialisation_matches_nn_linear_range():
    th.manual_seed(2)
    layer = VectorizedLinear(400, 30, 3)
    bound = 1 / 400**0.5
    assert layer.weight.abs().max() <= bound and layer.weight.abs().max() > 0.95 * bound
    assert not th.allclose(layer.weight[0], layer.weight[1])  # members start different


def test_bad_input_shape_is_rejected():
    layer = VectorizedLinear(4, 2, 3)
    with pytest.raises(ValueError, match=r"expects input \(B, 4\) or \(3, B, 4\)"):
        layer(th.randn(2, 5, 4))
    with pytest.raises(ValueError, match="n_members must be >= 1"):
        VectorizedLinear(4, 2, 0)


def test_frozen_parameters_still_pass_gradients_to_the_input():
    from sb3_hrl2e.common.vectorized import without_parameter_grads

    mlp = VectorizedMLP(4, 1, 2, net_arch=(8,))
    x = th.randn(2, 5, 4, requires_grad=True)
    with without_parameter_grads(mlp) as frozen:
        frozen(x).sum().backward()
    assert x.grad is not None and x.grad.abs().sum() > 0
    assert all(p.grad is None for p in mlp.parameters())
    assert all(p.requires_grad for p in mlp.parameters())  # restored afterwards
