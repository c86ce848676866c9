% Common sense the thesis says is missing [6.5.5] (SPEC §5). Each rule is tested alone in
% tests/axioms/test_axioms.py.
%
% Kinds (see thesis.lp): on_top_connects and the constraints are static; the three ramifications
% below are causal (they fire at the step that ends connected / initiates moved).

#program base.
axiom("on_top_connects",static).
axiom("contained is irreflexive",static).
axiom("on_top is irreflexive",static).
axiom("contained is acyclic",static).
axiom("on_top is acyclic",static).
axiom("disconnect_ends_on_top",causal).
axiom("content_moves_with_container",causal).
axiom("move_ends_support",causal).

#program state(t).

% on_top_connects: something on top of another object touches it.
derive("on_top_connects",connected(X,Y),(on_top(X,Y),),t) :- holds(on_top(X,Y),t).

% contained and on_top are irreflexive ...
violation("contained is irreflexive",contained(X,X),t) :- holds(contained(X,X),t).
violation("on_top is irreflexive",on_top(X,X),t) :- holds(on_top(X,X),t).

% ... and acyclic: no chain of containers (stack of objects) leads back to where it started.
% (With A2 containment is transitive, so a cycle already derives contained(x,x): the closure
% is then left out.)
inside(X,Y,t) :- holds(contained(X,Y),t), not transitive_containment.
inside(X,Z,t) :- inside(X,Y,t), holds(contained(Y,Z),t).
violation("contained is acyclic",contained(X,Y),t) :- holds(contained(X,Y),t), inside(Y,X,t), X != Y.
above(X,Y,t) :- holds(on_top(X,Y),t).
above(X,Z,t) :- above(X,Y,t), holds(on_top(Y,Z),t).
violation("on_top is acyclic",on_top(X,Y),t) :- holds(on_top(X,Y),t), above(Y,X,t), X != Y.

#program step(t).

% disconnect_ends_on_top: losing contact ends being on top (taking a cup off a bowl ends
% on_top(cup,bowl), which take_down's annotation, -connected(cup,bowl), alone does not say).
cause("disconnect_ends_on_top",del,on_top(X,Y),(connected(X,Y),),t) :-
    terminated(connected(X,Y),t), p(on_top(X,Y),t-1).

% content_moves_with_container: what a container holds moves with it.
cause("content_moves_with_container",add,moved(Y),(contained(X,Y),moved(X)),t) :-
    initiated(moved(X),t), holds(contained(X,Y),t-1).

% move_ends_support: what moves leaves its support -- what it stood on (on_top(x,z)) and what held
% it (contained(z,x)) -- unless the support moves in the same step (a container carries what it
% holds: content_moves_with_container) or the step puts it there again (put_on_top(x,z) twice).
% Putting the bowl on the plate, then on the tray, ends on_top(bowl,plate), so A4 no longer puts
% the cucumber in the bowl on the plate. What stands on or in x is not ended: it rides along
% (body.toml's riders), and moves only where an axiom says so.
cause("move_ends_support",del,on_top(X,Z),(on_top(X,Z),moved(X)),t) :-
    initiated(moved(X),t), p(on_top(X,Z),t-1), not initiated(moved(Z),t), not initiated(on_top(X,Z),t).
cause("move_ends_support",del,contained(Z,X),(contained(Z,X),moved(X)),t) :-
    initiated(moved(X),t), p(contained(Z,X),t-1), not initiated(moved(Z),t), not initiated(contained(Z,X),t).
