"""
CDR, the serialization of ROS 2 messages, for the fixed layouts of a control cycle (kinstack::cdr).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Float64Message', 'JointStatePositions']
class Float64Message:
    """
    A message whose CDR bytes are a fixed head and then float64 values, serialized once and its values
    rewritten in place: ``std_msgs/Float64MultiArray`` (an empty layout) or ``geometry_msgs/Twist``.
    The bytes are rclpy's ``serialize_message`` of the same message but for alignment padding, which
    CDR leaves unspecified (kinstack writes zeros).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    @staticmethod
    def float64_multi_array(n: typing.SupportsInt | typing.SupportsIndex) -> Float64Message:
        """
        A Float64MultiArray of ``n`` values (all zero).
        """
    @staticmethod
    def twist() -> Float64Message:
        """
        A Twist (linear x, y, z, angular x, y, z; all zero).
        """
    def pack(self, values: typing.Any) -> bytes:
        """
        Sets the values (a (size,) array, or one number for all) and returns the message's bytes.
        """
    @property
    def bytes(self) -> bytes:
        """
        The serialized message (encapsulation header first).
        """
    @property
    def size(self) -> int:
        ...
    @property
    def values(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The values, a new (size,) array.
        """
class JointStatePositions:
    """
    The positions of a ``sensor_msgs/JointState`` read in place from its CDR bytes (a subscription
    with ``raw=True``), when its names are, byte for byte, those of the message :meth:`learn` was
    given: a driver's usual stream. Any other message reads as None (other names or order, a
    big-endian sender, a position count other than the name count, a short buffer); the caller then
    deserializes it whole.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    @staticmethod
    def malformed(data: bytes) -> typing.Any:
        """
        Why ``data`` is not a whole little-endian JointState (header, names, positions, velocities, efforts within the buffer), or None: checked before rclpy's deserializer, which raises on such bytes and prints a line per message.
        """
    def __init__(self) -> None:
        ...
    def learn(self, data: bytes, order: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> bool:
        """
        Learns the names of ``data`` (a JointState's CDR bytes) and that slot i of :meth:`read` takes the message's position ``order[i]``. False, nothing learned, for bytes that are not a little-endian JointState with as many positions as names, or an index outside them.
        """
    def read(self, data: bytes) -> typing.Any:
        """
        The positions in the learned order (a new array), or None (see the class).
        """
    @property
    def learned(self) -> bool:
        ...
