"""The goalkeeper's behaviour: the thesis's state machine (§5.1.1.1) in the framework of
`behavior/framework.py`, the save sequence of §5.2, getting up, head control, positioning, and
the game states the GameController drives.

Options (components) and their states:

- ``GameControl`` (root, `behavior/game_control.py`): every state and sub-state of both
  protocols (initial, ready, set, playing, finished, penalized, HSL stopped, timeout, set plays,
  the shoot-out's penalty keeper and striker), chosen by common transitions on the `GameState`.
- ``Keeper`` (playing), the thesis's diagram plus what a game needs::

    [start] => SeekingGoal
    SeekingGoal     --goalFound-->   Positioning
    Positioning     --inPosition-->  SeekingBall
    Positioning     --goalLost-->    SeekingGoal
    SeekingBall     --ballFound-->   Defending
    Defending       --ballAtFeet-->  ClearingBall
    Defending       --ballNear-->    MovingToTheBall
    Defending       --ballLost-->    SeekingBall
    MovingToTheBall --ballNear-->    ClearingBall     (near enough to kick)
    MovingToTheBall --ballLost-->    SeekingBall
    ClearingBall    --ballCleared--> SeekingGoal
  added (§5.2 save sequence and game needs):
    Positioning / Defending / MovingToTheBall --shotIncoming--> Saving
    Saving   --savedDown--> Holding   --holdOver--> GettingUp
    Saving   --savedStanding--> Defending                       (squat: no fall)
    GettingUp --upAndBallAtFeet--> ClearingBall   --upright--> SeekingGoal (back to the goal
              centre by localization through Positioning)
    any thesis state --fallen--> GettingUp
    Defending / SeekingBall --displaced--> Positioning;  Defending --goalLost--> SeekingGoal
    MovingToTheBall --ballEscaped--> Positioning;  ClearingBall --clearTimeout--> SeekingGoal
    MovingToTheBall / ClearingBall --theirSetPlay--> Positioning (the other team's set play)
- ``ClearBall`` (called by ClearingBall): approach -> kick -> kicked (target).
- ``PenaltyKeeper`` / ``PenaltyStriker`` (shoot-out, their penalty kick): `game_control.py`,
  decisions in `penalty_keeper.py` / `penalty_striker.py`.

Order of evaluation (first true wins): fallen, then shotIncoming, then the thesis's transitions
in its order, then the added ones. shotIncoming also needs a ball in play (tracked without
jumps for `shot_min_track_s`, seen within `shot_seen_within_s`, rolling towards the goal) and
the keeper inside its penalty area, whatever the policy says. Near the feet the ball is below
the upper camera (the vision reads only that one), so a ball lost there is kept at
its last seen position for `ball_memory_s` (ballFound / ballAtFeet / clearing use it).

The thesis uses one name, ballNear, for two different distances; here Defending --ballNear-->
means "a slow ball inside the penalty area close enough to go for" (`ball_near_m`) and
MovingToTheBall --ballNear--> "close enough to line up the kick" (`kick_range_m`).

Behaviour never imports motion or the simulator: motions' reaches come in through
`KeeperInputs.motions`, the defence decision from a `DefencePolicy` handed to the constructor."""

from goalie.behavior.keeper.context import KeeperContext, keep_off_position
from goalie.behavior.keeper.module import Keeper
from goalie.behavior.keeper.parameters import KeeperInputs, KeeperParams
from goalie.representations.behavior import DEFENCE_MOTIONS

__all__ = [
    "DEFENCE_MOTIONS",
    "Keeper",
    "KeeperContext",
    "KeeperInputs",
    "KeeperParams",
    "keep_off_position",
]
