% Sequential planning by incremental (multi-shot) solving: the Python driver grounds
% base, state(0), check(0), then step(t), state(t), plan(t), check(t) for t = 1, 2, ...
% and solves with query(t) true until the goal is reached.

#program plan(t).
% Exactly one feasible action per step: the shortest plan is the one with fewest commands.
1 { occurs(A,t) : act(A), feasible(A) } 1.
effect(t,K,F) :- occurs(A,t), schema_effect(A,K,F).
% A planned state must be consistent with the axioms.
:- violation(_,_,t).

#program check(t).
#external query(t).
:- query(t), not goal(t).
