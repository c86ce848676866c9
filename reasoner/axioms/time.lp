% The time layer of mirror's reasoner (SPEC §5), shared by deduction and planning.
%
% Vocabulary (T is a time step; step T takes the state at T-1 to the state at T):
%   init(F)            F holds initially (a primitive fluent)
%   occurs(A,T)        action A happens at step T
%   effect(T,K,F)      the action at step T adds (K=add) or deletes (K=del) fluent F
%   cause(N,K,F,B,T)   ramification N adds/deletes F at step T because of the facts in tuple B
%   initiated(F,T), terminated(F,T)
%   p(F,T)             primitive fluent F holds at T (inertia applies to these only)
%   derive(N,F,B,T)    axiom N derives F at T from the facts in tuple B (a reified rule application)
%   holds(F,T)         F holds at T, primitive or derived
%   violation(N,F,T)   the state at T breaks constraint N at fact F
%
% Design rule: inertia applies to primitive fluents only. A static axiom's facts (derive/4,
% state(t)) are recomputed at every time step, so such a fact does not outlive the facts it was
% derived from. A causal axiom (cause/5, step(t)) fires at a step that initiates its trigger,
% reading the rest of its body in the state before the step; what it adds or deletes is then
% primitive and persists by inertia (A3: what a container held when it was cut stays divided).

#program base.
p(F,0) :- init(F).

#program step(t).
initiated(F,t)  :- effect(t,add,F).
terminated(F,t) :- effect(t,del,F).
initiated(F,t)  :- cause(_,add,F,_,t).
terminated(F,t) :- cause(_,del,F,_,t).

% Effects take hold; everything else primitive persists (the frame axiom).
p(F,t) :- initiated(F,t), not terminated(F,t).
p(F,t) :- p(F,t-1), not terminated(F,t).

% One step cannot both make and unmake a fact.
violation("conflicting effects",F,t) :- initiated(F,t), terminated(F,t).

#program state(t).
holds(F,t) :- p(F,t).
holds(F,t) :- derive(_,F,_,t).

% An action said F ends, but the axioms still derive F from what holds: the observations and
% the axioms disagree.
violation("effect contradicted by the axioms",F,t) :- terminated(F,t), holds(F,t).
