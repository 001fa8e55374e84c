"""
Managed (lifecycle) suite nodes: configure validates, activate starts output, deactivate holds.

:class:`ManagedNode` is an ``rclpy.lifecycle.LifecycleNode`` (the ``~/change_state``,
``~/get_state`` ... services of REP 2004 / navigation2 / ros2_control). A subclass puts what its
constructor did into :meth:`ManagedNode.setup` (declare and validate the parameters, create the
publishers, subscriptions and timers) and looks at ``self.active`` before it outputs anything:

* ``configure`` runs ``setup()``. A parameter the node refuses, or one its command line gives
  that it does not declare (a typo: ship_ros.node_support.refuse_unknown_parameters), fails
  the transition with the reason in the log and on /diagnostics; the node stays
  unconfigured, and a second configure (after ``param set``) tries again with the values
  then set;
* ``activate`` sets ``active``; the node's output starts (the sim's start gate may open);
* ``deactivate`` clears ``active`` and calls :meth:`ManagedNode.on_inactive` at once, where a
  node holds its safe output (the autopilot publishes rudder amidships, the guidance stops its
  heading reference and says /guidance_paused);
* a transition not valid in the current state is answered ``success: false`` (rclpy would let
  the error out of the service and end the node);
* ``cleanup`` is refused (the node keeps its configuration: restart it to start afresh);
  ``shutdown`` deactivates first.

``autostart`` (default true) configures and activates in the constructor, so a node started by
hand with ``ros2 run`` comes up active, and a refused parameter still ends it with exit code 2
(ship_ros.node_support.run_node). ``-p autostart:=false`` leaves it unconfigured for a
supervisor (run_mission drives the transitions).

``locked`` (default false, read-only; ``run_mission --locked`` sets it): while the node is
active it refuses every change from outside, each with the reason ``locked: ...`` in the
answer and in its log: a parameter set (``ros2 param set``, and so a new route on
/waypoints, which the waypoint manager takes through its ``waypoints_ned`` parameter), a
lifecycle transition (``ros2 lifecycle set``), and the guidance's ``~/pause`` and
``~/resume`` (:meth:`ManagedNode.refuse_if_locked`). Stopping the process (SIGINT) still
works: the lock guards the mission, not the machine. It is no access control: anyone on the
domain can still publish on the nodes' topics (docs/ros_integration.md, DDS security).
"""

from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from ship_common.node_settings import LifecycleSettings
from ship_common.params import ParameterError

RCLError = _rclpy.RCLError
SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE


class ManagedNode(LifecycleNode):
    """A suite node with a managed life (see the module docstring)."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        """Create the node; configure and activate it now unless ``autostart`` is false."""
        super().__init__(node_name, **kwargs)
        from ship_ros.node_support import ParamBinding
        for srv in self.services:
            if srv.srv_name.endswith('/change_state'):
                srv.callback = self._guarded(srv.callback)
        self.active = False
        self.configured = False
        self.configure_error: Exception | None = None
        self.lifecycle = ParamBinding(self, LifecycleSettings)
        self.add_on_set_parameters_callback(self._refuse_locked_parameters)
        if self.lifecycle.value.autostart:
            self.trigger_configure()
            if not self.configured:
                raise self.configure_error or ParameterError('', 'configure failed')
            self.trigger_activate()

    @property
    def locked(self) -> bool:
        """True while the node is active with ``locked`` set: it refuses changes from outside."""
        return self.active and self.lifecycle.value.locked

    def refuse_if_locked(self, what: str) -> str:
        """Return why ``what`` is refused while locked (and log it), or '' when it may go on."""
        if not self.locked:
            return ''
        reason = ('locked: %s refuses %s while active (locked is set: run_mission --locked)'
                  % (self.get_fully_qualified_name(), what))
        self.get_logger().warn(reason)
        return reason

    def _refuse_locked_parameters(self, params: list) -> SetParametersResult:
        names = ', '.join(p.name for p in params)
        reason = self.refuse_if_locked('a change of %s' % (names or 'parameters'))
        return SetParametersResult(successful=not reason, reason=reason)

    def _guarded(self, change_state: Any) -> Any:
        """Wrap ~/change_state: a transition not valid in the current state answers false."""
        def call(request: Any, response: Any) -> Any:
            reason = self.refuse_if_locked('the lifecycle transition %s'
                                           % (request.transition.label
                                              or request.transition.id))
            if reason:
                response.success = False
                return response
            try:
                return change_state(request, response)
            except RCLError as exc:      # rclpy lets it out, which would end the node
                self.get_logger().warn('transition %d refused: %s'
                                       % (request.transition.id, ' '.join(str(exc).split())))
                response.success = False
                return response
        return call

    def _check_undeclared_parameters(self, parameter_list: list) -> None:
        """Refuse undeclared parameters naming them (rclpy's own check names none)."""
        from ship_ros.node_support import undeclared
        undeclared(self, parameter_list)

    def setup(self) -> None:
        """Declare and validate parameters, create the entities (subclasses)."""

    def on_inactive(self) -> None:
        """Hold the safe output: called at deactivate (subclasses)."""

    def on_active(self) -> None:
        """Start what activation starts, after ``active`` is set (subclasses)."""

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Run :meth:`setup`; a refused parameter fails the transition with the reason."""
        if self.configured:
            return SUCCESS
        from ship_ros.node_support import (binding_count, drop_bindings,
                                           refuse_unknown_parameters)
        mark = binding_count(self)
        try:
            self.setup()
            refuse_unknown_parameters(self)
        except (ParameterError, ParameterException, ValueError) as exc:
            self.configure_error = exc
            reason = ' '.join(str(exc).split())
            self.get_logger().error('configure failed: parameter refused: %s' % reason)
            # What setup() declared before the refusal stays declared (so that it can be set
            # and configure tried again); its set-callbacks are dropped with its bindings.
            drop_bindings(self, mark)
            return FAILURE
        self.configured = True
        self.configure_error = None
        return SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start output."""
        self.active = True
        self.on_active()
        self.get_logger().info('active')
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop output and hold the safe output at once."""
        self.active = False
        if self.configured:
            self.on_inactive()
        self.get_logger().info('inactive: safe output held')
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Refuse: the node keeps its configuration (restart it to start afresh)."""
        self.get_logger().warn('cleanup refused: the node keeps its configuration; restart '
                               'the node to start afresh')
        return FAILURE

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop output."""
        if self.active and self.configured:
            self.on_inactive()
        self.active = False
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Hold the safe output; go back to unconfigured."""
        self.active = False
        if self.configured:
            self.on_inactive()
        return SUCCESS
