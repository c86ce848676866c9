% The four common-sense axioms of the thesis [6.5.5] (SPEC §5), written in the lexicon's
% argument order: contained(Container, Content) -- hiding(bucket,ball) gives contained(bucket,ball).
% The thesis writes them with an existential; they are meant universally, as here.
%
% Two kinds of axiom (axiom(Name, Kind) below; docs/planning.md):
%   static  a state constraint: it holds in every state, recomputed from the facts of that state
%           (derive/4 in state(t)); a derived fact does not outlive its premises.
%   causal  a law that fires at a step that initiates its trigger, the rest of its body read in
%           the state before the step (cause/5 in step(t)); its result is then a primitive fact
%           that persists by inertia.

#program base.
transitive_containment.   % A2 below makes containment transitive (read by commonsense.lp)
axiom("A1",static).
axiom("A2",static).
axiom("A3",causal).
axiom("A4",static).

#program state(t).

% A1  contained(y,x) & on_top(z,y) -> on_top(z,x)                                    [static]
%     What sits on a container also sits on what the container holds.
derive("A1",on_top(Z,X),(contained(Y,X),on_top(Z,Y)),t) :-
    holds(contained(Y,X),t), holds(on_top(Z,Y),t).

% A2  contained(y,x) & contained(z,y) -> contained(z,x)                              [static]
%     Containment is transitive: what the inner container holds, the outer one holds too.
derive("A2",contained(Z,X),(contained(Y,X),contained(Z,Y)),t) :-
    holds(contained(Y,X),t), holds(contained(Z,Y),t).

% A4  contained(y,x) & on_top(y,z) -> on_top(x,z)                                    [static]
%     What a container holds is on top of whatever the container is on top of.
derive("A4",on_top(X,Z),(contained(Y,X),on_top(Y,Z)),t) :-
    holds(contained(Y,X),t), holds(on_top(Y,Z),t).

#program step(t).

% A3  contained(y,x) & divided(y) -> divided(x)                            [causal, on divided(y)]
%     Cutting a container (a stack, a sandwich) also divides what it holds: the step that
%     divides y divides what y held before the step (and, through the initiated divided(x),
%     what x held). Hiding a whole thing in something already cut divides nothing.
cause("A3",add,divided(X),(contained(Y,X),divided(Y)),t) :-
    initiated(divided(Y),t), holds(contained(Y,X),t-1).
