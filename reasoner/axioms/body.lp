% Search constraints over the robot's body (SPEC §5, planning). The body itself — the ground
% grasp/ungrasp actions, their effects and every precondition (busy/2, held/2) — is generated
% from the action model reasoner/axioms/body.toml by reasoner/axioms/body.py and loaded just
% before this file. Everything here is redundant: it prunes the search, never a shortest plan.
%   hand(H), object(O)   the two hands and the objects present
%   act(A)               a ground action the planner may choose
%   tool(A,X)            X is the tool of A (its first argument)
%   pinned(A,Y)          A's patient Y must rest, held by no hand (body.toml: patient_unheld)

#defined pinned/2.
#defined watch/2.
#defined rides/3.
#defined stacked/2.
#defined carried/2.
#defined arg/2.
#defined rider_pair/1.
#defined move_clash/2.

#program plan(t).
% Redundant (sound for shortest plans): letting go and at once re-taking, or taking and at
% once letting go, leaves the state as it was, so no shortest plan does it.
:- occurs(grasp(H,O),t), occurs(ungrasp(H,O),t-1).
:- occurs(ungrasp(H,O),t), occurs(grasp(H,O),t-1).

% Redundant (sound for shortest plans, and they keep the least plan of the planner's
% tie-break): two neighbouring actions that commute are taken in rank order (rank(A,R): the
% position of A in clingo's term order, given by the planner). ge(t,R): the action at t has
% rank at least R (a ladder, so that comparing with the previous action grounds in linear
% size). Body actions on different hands and objects commute; so do a body action and an
% action whose tool is another object (holding is no premise of any axiom, and a tool only
% needs holding) — unless the body action takes or frees the other action's pinned patient.
% The planner adds the pairs of lexicon actions that commute; two of them that move interacting
% objects (planning.lp's move_clash) keep either order.
#program base.
body_act(grasp(H,O),H,O)   :- act(grasp(H,O)).
body_act(ungrasp(H,O),H,O) :- act(ungrasp(H,O)).

#program plan(t).
ge(t,R) :- occurs(A,t), rank(A,R).
ge(t,R) :- ge(t,R+1), R >= 0.
prev_body(t,H,O) :- occurs(A,t), body_act(A,H,O).
prev_tool(t,X)   :- occurs(A,t), tool(A,X).
prev_kind(t,N)   :- occurs(A,t), kind(A,N).
prev_pinned(t,Y) :- occurs(A,t), pinned(A,Y).
#program seq(t).
% Riders (body.toml's carried conditions; rides/3, stacked/2, carried/2 come from body.py): the
% action at t and the one before do not commute when one reads whether Z is carried (watch/2)
% and the other acts on something near Z (what Z stands on or in, what stands on or in it, or Z
% itself while it is stacked), or when the action at t needed the one before to end a ride. (The
% exact prover's one-action steps only; the fast planner's replay orders its steps.)
near(Z,O,t-1)     :- rides(Z,O,t-1).
near(Z,O,t-1)     :- rides(O,Z,t-1).
near(Z,Z,t-1)     :- stacked(Z,t-1).
watched(Z,t)      :- occurs(A,t), watch(A,Z).
touched(O,t)      :- occurs(A,t), arg(A,O).
near_watched(O,t) :- near(Z,O,t-2), watched(Z,t-1).
near_touched(Z,t) :- near(Z,O,t-2), touched(O,t-1).
rider_pair(t)     :- occurs(B,t), arg(B,O), near_watched(O,t).
rider_pair(t)     :- occurs(B,t), watch(B,Z), near_touched(Z,t).
rider_pair(t)     :- occurs(B,t), watch(B,Z), carried(Z,t-2).
#program plan(t).
:- occurs(B,t), body_act(B,H2,O2), prev_body(t-1,H1,O1), H1 != H2, O1 != O2, rank(B,R), ge(t-1,R+1), not rider_pair(t).
:- occurs(B,t), tool(B,X), prev_body(t-1,_,O), X != O, not pinned(B,O), rank(B,R), ge(t-1,R+1), not rider_pair(t).
:- occurs(B,t), body_act(B,_,O), prev_tool(t-1,X), X != O, not prev_pinned(t-1,O), rank(B,R), ge(t-1,R+1), not rider_pair(t).
:- occurs(B,t), kind(B,N2), prev_kind(t-1,N1), commuting(N1,N2), rank(B,R), ge(t-1,R+1), not rider_pair(t),
   not move_clash(B,t-1).
