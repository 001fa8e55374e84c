"""How the QoS watch names the node of a graph endpoint, known or not yet discovered."""

from types import SimpleNamespace

from ship_ros.qos_watch import _endpoint, UNDISCOVERED


def test_a_known_node_is_named_with_its_namespace():
    assert _endpoint(SimpleNamespace(node_name='ship_sim', node_namespace='/')) == '/ship_sim'
    assert _endpoint(SimpleNamespace(node_name='ship_sim', node_namespace='/vessel1')) == \
        '/vessel1/ship_sim'


def test_a_node_not_yet_discovered_is_said_so_not_named_with_rmws_placeholder():
    # What rmw reports before the participant's node names have arrived (seen under load).
    info = SimpleNamespace(node_name='_NODE_NAME_UNKNOWN_',
                           node_namespace='_NODE_NAMESPACE_UNKNOWN_')
    assert _endpoint(info) == UNDISCOVERED == 'a node not yet discovered'
