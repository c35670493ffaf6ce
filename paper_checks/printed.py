r"""The paper's formulas as printed, in LaTeX, one per claim (from the careful transcription).

The PDF's extraction garbles every formula; ``shared/paper/TRANSCRIPTION.md`` reads each one.
A claim's ``statement`` keeps the paper's words in plain text (what a terminal shows); this
table gives the same printed formula in LaTeX so that the documentation can typeset it.  It is
the paper's text, not a verdict: nothing here is checked, and a formula that fails keeps its
printed form (the correction is the check's output).  Claims that are prose (Remark 3, the
simulations) have no entry.

Conventions (the paper's): ``N_c`` the control horizon, :math:`S_m=\sum_{r\le m} v_r`,
:math:`T_m=\sum_{j\le m} v_{N_c-j}`.
"""

from __future__ import annotations

__all__ = ["PRINTED_TEX", "PRINTED_NUMBERS", "printed_tex"]

#: Every number printed in the paper (its title block and body up to the references, author addresses
#: left out), as written: equation, section and figure numbers, sizes, weights, initial states, axis
#: ticks, timings.  A hand-written documentation page may state these and no other digit
#: (``tests/test_typed.py``); any other number on a page is generated from a computation.
PRINTED_NUMBERS = frozenset(
    (
        "0",
        "0.2",
        "0.25",
        "0.3",
        "0.5",
        "0.6",
        "1",
        "2",
        "3",
        "3.06",
        "4",
        "5",
        "6",
        "7",
        "8",
        "9",
        "10",
        "11",
        "12",
        "13",
        "14",
        "15",
        "16",
        "17",
        "18",
        "19",
        "20",
        "21",
        "22",
        "23",
        "24",
        "25",
        "26",
        "27",
        "28",
        "29",
        "30",
        "31",
        "32",
        "33",
        "50",
        "109",
        "114",
        "2012",
        "00716756",  # the HAL identifier printed on the copy (hal-00716756)
    )
)

PRINTED_TEX: dict[str, str] = {
    "D2": r"\dot x_1 = v,\quad \dot x_2 = w,\quad \dot x_k = x_{k-1} v\ (3 \le k \le n);\qquad p = n - 1",
    "E1": r"x = \Big(x_c,\ \frac{\tan\phi}{l\cos^3\theta},\ \tan\theta,\ y_c\Big),\quad v = u_1\cos\theta,\quad "
    r"w = \frac{u_2}{l\cos^3\theta\cos^2\phi} + \frac{3\tan^2\phi\,\sin\theta\,u_1}{l^2\cos^4\theta}",
    "A.16": r"x\cdot y = \exp(A y_1)\,x + y,\qquad a_{i+1,i} = 1\ (i \ge 2),\ \text{other entries } 0",
    "A.16-left-invariance": r"dL_\sigma(\tau)\,X(\tau) = X(L_\sigma(\tau)),\qquad L_\sigma(\tau) = \sigma\tau",
    "A.17": r"s(\tilde\nu) = x_0\, e^{Y_1}(0)\, e^{Y_2}(0)\cdots e^{Y_{N_c}}(0),\qquad x_0 = 0:\ "
    r"s = x(1)\,x(2)\cdots x(N_c)",
    "A.18": r"x(j) = \Big(v_j,\ w_j,\ \frac{v_j w_j}{2},\ \dots,\ \frac{v_j^{\,n-2} w_j}{(n-1)!}\Big)",
    "A.19": r"s(\tilde\nu) = \begin{pmatrix} \mathbf 1^T & 0 \\ 0 & \mathbf 1^T \\ 0_{n-2,N_c} & B(\tilde\nu)"
    r"\end{pmatrix} \tilde\nu",
    "A.20": r"b_{i,N_c} = \frac{v_{N_c}^{\,i}}{(i+1)!},\qquad b_{i,j} = \sum_{r=0}^{i} "
    r"\frac{\big(\sum_{q=j+1}^{N_c} v_q\big)^{i-r} v_j^{\,r}}{(i-r)!\,(r+1)!}\quad (j \le N_c - 1)",
    "A.21": r"s_1 = s_2 = 0:\quad (s_3, \dots, s_n) = \bar B(\tilde\nu)\,\bar w,\qquad \bar w = (w_1, \dots, "
    r"w_{N_c-1})",
    "A.22": r"\bar b_{i,j} = \frac{(-1)^{i+1}}{(i+1)!}\Big[S_{N_c-1}^{\,i} - \sum_{q=0}^{i}\binom{i+1}{q} "
    r"v_j^{\,i-q} S_{j-1}^{\,q}\Big]",
    "A.22-sum": r"\sum_{j=1}^{N_c-1} v_j\,\bar b_{i,j} = 0\quad \text{for all } i",
    "A.23": r"(s_3, \dots, s_n) = D(\tilde\nu)\,\lambda,\qquad \lambda_j = w_j - \frac{v_j w_{N_c-1}}{v_{N_c-1}},\ "
    r"j = 1, \dots, N_c - 2",
    "A.24": r"\begin{pmatrix} 0_{N_c-3} \\ s_{N_c} \\ \vdots \\ s_n \end{pmatrix} = \begin{pmatrix} C & E \\ "
    r"\bar b_{N_c,1} & R_{N_c} \\ \vdots & \vdots \\ \bar b_{n,1} & R_n \end{pmatrix} \lambda",
    "A.25": r"s_{N_c+q} = \big(\bar b_{N_c+q,1} - R_{N_c+q} E^{-1} C\big)\,\lambda_1",
    "A.26": r"F_{N_c+q} = \begin{pmatrix} C & E \\ \bar b_{N_c+q,1} & R_{N_c+q} \end{pmatrix}",
    "A.27": r"s_{N_c+q} = \frac{\det F_{N_c+q}}{(-1)^{N_c-3}\det E}\,\lambda_1",
    "A.28": r"U_{i,i} = \frac{(-1)^{i+1}}{(i+1)!}\Big(\sum_{j=i+1}^{N_c-1} v_j\Big)\prod_{j=1}^{i-1}\sum_{r=j}^{i} v_r"
    r"\ (i \le N_c - 3),\quad U_{N_c-2,N_c-2} = \frac{(-1)^{N_c-1}}{(N_c-1)!}\,v_{N_c-1}"
    r"\prod_{j=1}^{N_c-3}\Big(\sum_{r=j}^{N_c-2} v_r\Big) P_{N_c,q}",
    "A.29": r"P_{N_c,q} = \frac{(-1)^q (N_c-1)!}{(N_c+q-1)!}\sum_{|I|=q}\binom{N_c+q-2}{I_1}\binom{N_c+q-3-I_1}{I_2}"
    r"\cdots v_1^{I_1}\cdots v_{N_c-1}^{I_{N_c-1}},\qquad P_{N_c,0} = 1",
    "A.30": r"\det F_{N_c+q} = \frac{(-1)^{N_c(N_c-1)/2-1}\,v_{N_c-1}}{\prod_{i=1}^{N_c-1} i!}\prod_{i=2}^{N_c-2}"
    r"\Big[\prod_{j=1}^{N_c-i}\sum_{r=j}^{j+i-1} v_r\Big] P_{N_c,q}",
    "A.31": r"\det E = \frac{(-1)^{N_c(N_c-1)/2+1}}{\prod_{i=1}^{N_c-2} "
    r"i!}\prod_{i=2}^{N_c-3}\Big[\prod_{j=2}^{N_c-1-i}"
    r"\sum_{r=j}^{j+i-1} v_r\Big]\sum_{i=0}^{N_c-3}\Big[\prod_{j=1}^{i} S_j\prod_{j=1}^{N_c-3-i}(-T_j)\Big]",
    "A.32": r"s_{N_c+q} = \frac{(-1)^{N_c-1}\,v_{N_c-1}\prod_{i=2}^{N_c-2}(S_i T_i)\,P_{N_c,q}\,\lambda_1}"
    r"{(N_c-1)!\sum_{i=0}^{N_c-3}\big[\prod_{j=1}^{i} S_j\prod_{j=1}^{N_c-3-i}(-T_j)\big]}",
    "A.32-numerator": r"\text{the numerator of (A.32) is not } 0 \iff v_{N_c-1} \ne 0,\quad "
    r"\text{no sum of fewer than } N_c - 2 \text{ successive } v_i \text{ is } 0",
    "A.33": r"s_{N_c+q} = s_{N_c}\,P_{N_c,q}\ (q = 1, \dots, n - N_c);\quad N_c \le n - 1:\ "
    r"s_1 = \dots = s_{n-1} = 0 \Rightarrow s_n = 0",
    "P1-necessary": r"N_c \le p = n - 1 \Rightarrow s \text{ is not onto}",
    "P1-sufficient": r"N_c = p + 1 = n \Rightarrow s \text{ is onto}",
    "IV.6": r"Q(j) = \alpha\,Q(j-1),\ \alpha \ge 1",
}


def printed_tex(claim_id: str) -> str | None:
    """The printed formula of ``claim_id`` in LaTeX, or ``None`` for a claim in prose.

    Parameters
    ----------
    claim_id : str
        A registered claim id, e.g. ``"A.20"``.

    Returns
    -------
    str or None

    Examples
    --------
    >>> printed_tex("A.27").startswith("s_{N_c+q}")
    True
    >>> printed_tex("S1") is None
    True
    """
    return PRINTED_TEX.get(claim_id)
