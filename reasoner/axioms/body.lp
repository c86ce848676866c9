% The robot's body as preconditions of planned actions (SPEC §5, planning).
%   hand(H), object(O)   the two hands and the objects present
%   act(A)               a ground action the planner may choose
%   tool(A,X)            X is the tool of A (its first argument): it must be held to act
%   schema_effect(A,K,F) action A adds (K=add) or deletes (K=del) F

#program base.
act(grasp(H,O))   :- hand(H), object(O).
act(ungrasp(H,O)) :- hand(H), object(O).
schema_effect(grasp(H,O),add,holding(H,O))   :- act(grasp(H,O)).
schema_effect(ungrasp(H,O),del,holding(H,O)) :- act(ungrasp(H,O)).

#program plan(t).
busy(H,t-1) :- hand(H), p(holding(H,O),t-1).
held(O,t-1) :- hand(H), p(holding(H,O),t-1).

% A grasp needs a free hand (so a hand holds at most one object) and a free object.
:- occurs(grasp(H,O),t), busy(H,t-1).
:- occurs(grasp(H,O),t), held(O,t-1).
% Only what is held can be let go.
:- occurs(ungrasp(H,O),t), not p(holding(H,O),t-1).
% An action's tool must be in a hand.
:- occurs(A,t), tool(A,X), not held(X,t-1).

% Redundant (sound for shortest plans): letting go and at once re-taking, or taking and at
% once letting go, leaves the state as it was, so no shortest plan does it.
:- occurs(grasp(H,O),t), occurs(ungrasp(H,O),t-1).
:- occurs(ungrasp(H,O),t), occurs(grasp(H,O),t-1).

% Redundant (sound for shortest plans, and they keep the least plan of the planner's
% tie-break): two neighbouring actions that commute are taken in clingo's term order. Body
% actions on different hands and objects commute; so do a body action and an action whose
% tool is another object (holding is no premise of any axiom, and a tool only needs holding).
#program base.
body_act(grasp(H,O),H,O)   :- act(grasp(H,O)).
body_act(ungrasp(H,O),H,O) :- act(ungrasp(H,O)).

#program plan(t).
:- occurs(A,t-1), occurs(B,t), body_act(A,H1,O1), body_act(B,H2,O2), H1 != H2, O1 != O2, B < A.
:- occurs(A,t-1), occurs(B,t), body_act(A,_,O), tool(B,X), X != O, B < A.
:- occurs(A,t-1), occurs(B,t), tool(A,X), body_act(B,_,O), X != O, B < A.
