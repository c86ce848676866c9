% Planning by incremental (multi-shot) solving: the Python driver grounds base, state(0),
% check(0), then step(t), state(t), plan(t), MODE(t), check(t) for t = 1, 2, ... and solves with
% query(t) true until the goal is reached. MODE is one of
%   seq  one action per step: the first horizon with a plan gives a shortest plan (the exact
%        prover, planner.plan(..., optimal=True));
%   par  parallel steps (the fast planner, planner.plan(..., optimal=False)): a set of actions
%        per step such that every order of them is a valid sequence with the same result.

#program plan(t).
effect(t,K,F) :- occurs(A,t), schema_effect(A,K,F).
% A planned state must be consistent with the axioms.
:- violation(_,_,t).

% Moves, object by object (commonsense.lp's move_ends_support; the planner leaves this law out of
% commuting/2): dm(A,X,t) -- the action at t moves X; mv_at(X,t) -- X moves at t, itself or as what
% a moving container holds (content_moves_with_container). Two actions do not give one result in
% either order, or in one step, when they move one thing, or two things one of which stands on or
% in the other (a support the step would spare, a sequence ends), or when one moves something out
% of a container the other cuts (A3 reads containment before the step): par forbids such a step
% (P5), and move_clash(A,t-1) -- the action A at t would so interact with the step before --
% excuses A from the earliest-step normal form and body.lp's ladder (read per object, so it may
% excuse more than needed, which only keeps more orders).
#defined schema_effect/3.
dm(A,X,t)     :- occurs(A,t), schema_effect(A,add,moved(X)).
mv_at(X,t)    :- dm(_,X,t).
mv_at(Y,t)    :- mv_at(X,t), holds(contained(X,Y),t-1).
cut_at(Y,t)   :- occurs(A,t), schema_effect(A,add,divided(Y)).
near(X,Y,t-1) :- p(on_top(X,Y),t-1).
near(X,Y,t-1) :- p(contained(X,Y),t-1).
out_of(Y,t)   :- mv_at(X,t), holds(contained(Y,X),t-1), not mv_at(Y,t).
co_ride(X,Y,t) :- p(on_top(X,Y),t-1), holds(contained(W,X),t-1), holds(contained(W,Y),t-1), mv_at(W,t).
hot0(X,t-1)   :- mv_at(X,t-1).
hot0(X,t-1)   :- near(X,Y,t-2), mv_at(Y,t-1).
hot0(X,t-1)   :- near(Y,X,t-2), mv_at(Y,t-1).
hot0(X,t-1)   :- cut_at(Y,t-1), holds(contained(Y,X),t-2).
hot(X,t-1)    :- hot0(X,t-1).
hot(X,t-1)    :- holds(contained(X,Y),t-2), hot0(Y,t-1).
move_clash(A,t-1) :- occurs(A,t), t > 1, schema_effect(A,add,moved(X)), hot(X,t-1).
move_clash(A,t-1) :- occurs(A,t), t > 1, schema_effect(A,add,divided(Y)), out_of(Y,t-1).

#program seq(t).
% Exactly one feasible action per step: the shortest plan is the one with fewest commands.
1 { occurs(A,t) : act(A), feasible(A) } 1.

#program base.
lexicon_kind(N) :- kind(_,N).
% A lexicon action without arguments has no kind: it never shares a step (see par below).
bare_act(A) :- act(A), not body_act(A,_,_), not kind(A,_).

#program par(t).
% Any set of feasible actions; the solver tries "not done" first (a sign heuristic: it looks
% for plans with few actions first; needs --heuristic=Domain).
{ occurs(A,t) : act(A), feasible(A) }.
#heuristic occurs(A,t) : act(A). [1,false]

% (P1) A hand, and an object, take part in at most one grasp or ungrasp per step.
:- hand(H), #count { A : occurs(A,t), body_act(A,H,_) } > 1.
:- object(O), #count { A : occurs(A,t), body_act(A,_,O) } > 1.
% (P2) A tool is not let go in the step it works (a grasp of it fails anyway: it is held).
used_tool(X,t) :- occurs(A,t), tool(A,X).
:- used_tool(X,t), occurs(ungrasp(_,X),t).
% (P3) Lexicon actions share a step only when they commute (commuting/2, given by the planner:
% both only add facts and no causal law reads what the other adds); an action without
% arguments is alone among them.
used_kind(N,t) :- occurs(A,t), kind(A,N).
:- used_kind(N,t), used_kind(M,t), N < M, not commuting(N,M).
:- lexicon_kind(N), not commuting(N,N), #count { A : occurs(A,t), kind(A,N) } > 1.
:- occurs(A,t), bare_act(A), #count { B : occurs(B,t), act(B), not body_act(B,_,_) } > 1.
% (P5) Moves that interact object by object (above) do not share a step.
:- object(X), #count { A : dm(A,X,t) } > 1.
:- dm(_,X,t), holds(contained(X,Y),t-1), dm(_,Y,t), X != Y.
:- p(on_top(X,Y),t-1), mv_at(X,t), mv_at(Y,t), not co_ride(X,Y,t).
:- cut_at(Y,t), out_of(Y,t).
% (P4) A patient that must rest (pinned/2, body.toml's patient_unheld) is not taken or let go in
% the step that acts on it.
pinned_at(Y,t) :- occurs(A,t), pinned(A,Y).
:- pinned_at(Y,t), occurs(B,t), body_act(B,_,Y).
% Holding is no premise of any shipped axiom, so grasps and ungrasps commute with lexicon actions
% whose tool and pinned patient they leave alone: (P1)-(P4) make every order of a step's actions
% equal, and valid but for riders (body.toml's carried conditions): a grasp of O lifts what stands
% on or in O, an ungrasp of Y puts Y down on the tool it stands on. A step whose canonical order
% breaks a carried condition has a valid order (what a grasp would lift, and the action on a tool's
% rider, first: stacks are acyclic), which the planner's replay finds.

% Earliest steps (a normal form, t > 1): an action at step t could not have been done at t-1,
% because what it needs came about at t-1 or something done at t-1 does not commute with it.
% Every parallel plan has one such form (move each action to its earliest step), with the
% same commands; it leaves one plan per set of commands and dependency order.
hand_full(H,t-1) :- hand(H), p(holding(H,_),t-1).
obj_held(O,t-1)  :- object(O), p(holding(_,O),t-1).
body_hand(H,t)   :- occurs(A,t), body_act(A,H,_).
body_obj(O,t)    :- occurs(A,t), body_act(A,_,O).
blocked(N,t)     :- lexicon_kind(N), used_kind(M,t), not commuting(M,N).
blocked(N,t)     :- lexicon_kind(N), occurs(A,t), bare_act(A).
% A grasp, or an action whose patient must rest, waits for its object to stop riding on a held
% thing (carried/2, generated from body.toml): then it could not have been done a step earlier.
% (An action on its tool's rider cannot wait: nothing but letting go of the tool ends the ride.)
#defined carried/2.
:- occurs(grasp(H,O),t), t > 1, not hand_full(H,t-2), not obj_held(O,t-2),
   not body_hand(H,t-1), not body_obj(O,t-1), not pinned_at(O,t-1), not carried(O,t-2).
:- occurs(ungrasp(H,O),t), t > 1, p(holding(H,O),t-2),
   not body_hand(H,t-1), not body_obj(O,t-1), not used_tool(O,t-1).
:- occurs(A,t), t > 1, kind(A,N), tool(A,X), obj_held(X,t-2),
   not body_obj(X,t-1), not blocked(N,t-1), not pinned_moved(A,t-1), not move_clash(A,t-1).
pinned_moved(A,t-1) :- occurs(A,t), pinned(A,Y), body_obj(Y,t-1).
pinned_moved(A,t-1) :- occurs(A,t), pinned(A,Y), carried(Y,t-2).

% Hand symmetry: while both hands are empty the rest of a plan can swap them, so a step that
% starts with both hands empty grasps with the left hand if it grasps at all -- unless the
% hands differ for the feasibility check (one arm cannot reach something the other can).
hands_differ :- act(grasp(H,O)), feasible(grasp(H,O)), hand(H2), H2 != H, not feasible(grasp(H2,O)).
hands_differ :- act(ungrasp(H,O)), feasible(ungrasp(H,O)), hand(H2), H2 != H, not feasible(ungrasp(H2,O)).
hands_differ :- infeasible_use(_,_).
#defined infeasible_use/2.
:- not hands_differ, occurs(grasp(right_hand,_),t), not occurs(grasp(left_hand,_),t),
   not hand_full(left_hand,t-1), not hand_full(right_hand,t-1).

#program cost(t).
% The fast planner's objective: fewest commands.
#minimize { 1,A,t : occurs(A,t) }.

#program check(t).
#external query(t).
:- query(t), not goal(t).
